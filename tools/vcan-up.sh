#!/usr/bin/env bash
# Brings up a virtual CAN interface on a Linux host, so that acas-fc and `acas stream` run there
# natively, exactly as on the emulated board (tools/fce): loads the vcan module, creates the
# interface if it is missing and sets it up. Uses sudo when not root.
#
#   tools/vcan-up.sh [IFACE]        # default vcan0
set -euo pipefail

iface=${1:-vcan0}
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "vcan-up.sh: not root and sudo not found; run as root" >&2; exit 1; }
  SUDO=sudo
else
  SUDO=
fi

for tool in modprobe ip; do
  command -v "${tool}" >/dev/null || PATH=${PATH}:/sbin:/usr/sbin
  command -v "${tool}" >/dev/null || { echo "vcan-up.sh: ${tool} not found (install kmod and iproute2)" >&2; exit 1; }
done
$SUDO modprobe vcan || {
  echo "vcan-up.sh: cannot load the vcan module: this kernel has no CAN support (a container" \
       "or a cloud kernel without it); use the flight-computer emulator, tools/fce" >&2
  exit 1
}
if ! ip link show "${iface}" >/dev/null 2>&1; then
  $SUDO ip link add dev "${iface}" type vcan
fi
$SUDO ip link set up "${iface}"
ip -details link show "${iface}"
echo "vcan-up.sh: ${iface} is up"

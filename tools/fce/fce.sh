#!/usr/bin/env bash
# The flight-computer emulator: a real Debian arm64 Linux kernel with vcan0 on an emulated aarch64
# board (qemu-system-aarch64 -M virt, no KVM needed). tools/fce/README.md has the details.
#
#   fce.sh image [--out DIR] [--cache DIR] [--force]
#       Downloads (once) the Debian arm64 kernel, busybox-static, can-utils and libc6 packages and
#       builds the board's base image in DIR (default build/fce): vmlinuz and initrd.cpio.
#   fce.sh run --image DIR --script FILE --out DIR [--put HOST_PATH[:GUEST_PATH]]...
#              [--cpu cortex-a72|cortex-a76|max] [--timeout S] [--mem MIB] [--smp N]
#              [--disk-mib MIB] [--live]
#       Boots the board with FILE as /guest/run.sh and the --put files loaded (GUEST_PATH defaults
#       to /guest/NAME), runs the script, and copies what it wrote under /out into DIR, with the
#       console in DIR/console.log and a summary in DIR/fce-run.json. Exits with the script's
#       status; 124 when the board had to be killed at the timeout; 125 when the board failed.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
here="${repo}/tools/fce"

die() {
  echo "fce: $*" >&2
  exit 125
}

need_tools() {
  local t
  for t in "$@"; do
    command -v "$t" >/dev/null || die "'$t' not found; install it with tools/setup.sh"
  done
}

# --- image ---------------------------------------------------------------------------------------

# The modules the board needs, in insertion order before their dependencies are added: SocketCAN
# and vcan (issue 4), and the virtio-mmio block driver for the result disk.
board_modules=(can can-raw can-dev vcan virtio_mmio virtio_blk)

# The newest cached .deb of an arm64 package, downloaded first if the cache has none.
fetch_deb() {
  local pkg=$1 cache=$2 deb
  deb=$(find "$cache" -maxdepth 1 -name "${pkg}_*_arm64.deb" | sort -V | tail -n 1)
  if [ -z "$deb" ]; then
    echo "fce: downloading ${pkg}:arm64" >&2
    (cd "$cache" && apt-get download -q "${pkg}:arm64" >/dev/null 2>"${cache}/apt.err") ||
      die "could not download ${pkg}:arm64 ($(tail -n 1 "${cache}/apt.err")); is the arm64 architecture added and apt-get update run (tools/setup.sh)?"
    deb=$(find "$cache" -maxdepth 1 -name "${pkg}_*_arm64.deb" | sort -V | tail -n 1)
    [ -n "$deb" ] || die "apt-get download ${pkg}:arm64 left no ${pkg}_*_arm64.deb in ${cache}"
  fi
  echo "$deb"
}

# The kernel package that linux-image-arm64 currently points to (e.g. linux-image-6.1.0-58-arm64).
kernel_package() {
  local pkg
  pkg=$(apt-cache depends linux-image-arm64:arm64 2>/dev/null |
    sed -n 's/^ *Depends: \(linux-image-[^: ]*\).*/\1/p' | head -n 1)
  [ -n "$pkg" ] || die "apt-cache knows no linux-image-arm64:arm64; add the arm64 architecture and run apt-get update (tools/setup.sh)"
  echo "$pkg"
}

# Dependencies of a kernel module, from its .modinfo section (the .deb ships no modules.dep).
module_depends() {
  aarch64-linux-gnu-objcopy -O binary --only-section=.modinfo "$1" /dev/stdout |
    tr '\0' '\n' | sed -n 's/^depends=//p' | tr ',' ' '
}

module_file() {
  local name=$1 kdir=$2 file
  file=$(find "$kdir" \( -name "${name}.ko" -o -name "${name//-/_}.ko" -o -name "${name//_/-}.ko" \) | head -n 1)
  [ -n "$file" ] || die "module ${name}.ko not found for kernel $(basename "$(dirname "$kdir")") under ${kdir}"
  echo "$file"
}

# Appends a module to the load order after its dependencies (depth-first; the dependency graph of
# these few modules is shallow and acyclic, as the kernel requires).
add_module() {
  local name=$1 kdir=$2 file dep
  case " ${load_order[*]-} " in *" ${name} "*) return ;; esac
  file=$(module_file "$name" "$kdir")
  for dep in $(module_depends "$file"); do
    add_module "$dep" "$kdir"
  done
  load_order+=("$name")
  module_files+=("$file")
}

cmd_image() {
  local out="${repo}/build/fce" cache="" force=""
  while [ $# -gt 0 ]; do
    case $1 in
      --out) out=$2; shift 2 ;;
      --cache) cache=$2; shift 2 ;;
      --force) force=1; shift ;;
      *) die "image: unknown argument '$1' (usage: fce.sh image [--out DIR] [--cache DIR] [--force])" ;;
    esac
  done
  need_tools apt-get apt-cache dpkg-deb cpio aarch64-linux-gnu-objcopy
  cache=${cache:-${out}/debs}
  mkdir -p "$out" "$cache"
  out=$(cd "$out" && pwd)
  cache=$(cd "$cache" && pwd)

  # A cached kernel is reused as it is, so the board stays the same (and builds offline) until the
  # cache is deleted; only the first build asks apt which kernel is current.
  local kpkg debs=() pkg
  kpkg=$(find "$cache" -maxdepth 1 -name 'linux-image-*-arm64_*_arm64.deb' -printf '%f\n' | sort -V | tail -n 1)
  kpkg=${kpkg%%_*}
  [ -n "$kpkg" ] || kpkg=$(kernel_package)
  for pkg in "$kpkg" busybox-static can-utils libc6; do
    debs+=("$(fetch_deb "$pkg" "$cache")")
  done

  # Rebuilding costs a few seconds (unpacking the kernel); skip it when nothing it depends on changed.
  local stamp
  stamp=$( (printf '%s\n' "${debs[@]##*/}"; sha256sum "${here}/fce.sh" "${here}/init" | cut -d' ' -f1) | sha256sum | cut -d' ' -f1)
  if [ -z "$force" ] && [ -f "${out}/initrd.cpio" ] && [ "$(cat "${out}/stamp" 2>/dev/null)" = "$stamp" ]; then
    echo "fce: image in ${out} is up to date"
    cat "${out}/manifest.txt"
    return
  fi

  # Global, for the exit trap.
  work="${out}/unpacked"
  rm -rf "$work"
  mkdir -p "$work"
  trap 'rm -rf "${work:-}"' EXIT
  local i
  for i in "${!debs[@]}"; do
    dpkg-deb -x "${debs[$i]}" "${work}/${i}"
  done
  local kroot="${work}/0" version
  version=$(find "${kroot}/lib/modules" -mindepth 1 -maxdepth 1 -type d -printf '%f\n' 2>/dev/null | head -n 1 || true)
  [ -n "$version" ] || die "${debs[0]##*/} has no lib/modules/VERSION"
  [ -f "${kroot}/boot/vmlinuz-${version}" ] || die "${debs[0]##*/} has no boot/vmlinuz-${version}"

  load_order=()
  module_files=()
  for pkg in "${board_modules[@]}"; do
    add_module "$pkg" "${kroot}/lib/modules/${version}/kernel"
  done

  # The initramfs tree: busybox (its applets are linked by /init), the modules and their load
  # order, can-utils with the libc they are linked against, and the empty mount points.
  local root="${work}/root"
  mkdir -p "${root}"/{bin,lib/modules/fce,usr/bin,proc,sys,dev,tmp,out,guest}
  install -m 755 "${here}/init" "${root}/init"
  cp "${work}/1/bin/busybox" "${root}/bin/busybox"
  cp "${work}/2/usr/bin/"* "${root}/usr/bin/"
  cp -a "${work}/3/lib/." "${root}/lib/"
  cp "${module_files[@]}" "${root}/lib/modules/fce/"
  local name
  for name in "${module_files[@]}"; do basename "$name"; done >"${root}/lib/modules/fce/load-order"
  (cd "$root" && find . | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet) >"${out}/initrd.cpio.tmp"
  mv "${out}/initrd.cpio.tmp" "${out}/initrd.cpio"
  cp "${kroot}/boot/vmlinuz-${version}" "${out}/vmlinuz"

  {
    echo "kernel:    ${version} (${debs[0]##*/})"
    echo "busybox:   ${debs[1]##*/}"
    echo "can-utils: ${debs[2]##*/} (with ${debs[3]##*/})"
    echo "modules:   ${load_order[*]} (inserted in this order)"
    echo "image:     ${out}/vmlinuz ($(du -h "${out}/vmlinuz" | cut -f1)), ${out}/initrd.cpio ($(du -h "${out}/initrd.cpio" | cut -f1))"
  } >"${out}/manifest.txt"
  echo "$stamp" >"${out}/stamp"
  echo "fce: built the board image in ${out}"
  cat "${out}/manifest.txt"
}

# --- run -----------------------------------------------------------------------------------------

# Stages one --put argument HOST_PATH[:GUEST_PATH] into the extra initramfs tree.
stage_put() {
  local arg=$1 tree=$2 host guest
  guest=${arg##*:}
  if [[ "$arg" == *:* && "$guest" == /* ]]; then
    host=${arg%:*}
  else
    host=$arg
    guest=/guest/$(basename "$arg")
  fi
  [ -e "$host" ] || die "run: --put ${arg}: ${host} does not exist"
  case $guest in
    /init | /guest/run.sh | /out | /out/*) die "run: --put ${arg}: ${guest} is reserved" ;;
  esac
  mkdir -p "${tree}$(dirname "$guest")"
  cp -rL "$host" "${tree}${guest}"
}

# Empties an output directory only when an earlier run made it, so a mistyped --out loses nothing.
prepare_out() {
  local dir=$1
  if [ -d "$dir" ] && [ -n "$(ls -A "$dir")" ]; then
    [ -f "${dir}/fce-run.json" ] ||
      die "run: --out ${dir} is not empty and not the output of an earlier run; choose an empty or new directory"
    find "$dir" -mindepth 1 -delete
  fi
  mkdir -p "$dir"
}

cmd_run() {
  local image="" script="" out="" cpu=cortex-a72 timeout=120 mem=512 smp=1 disk=64 live="" puts=()
  while [ $# -gt 0 ]; do
    case $1 in
      --image) image=$2; shift 2 ;;
      --script) script=$2; shift 2 ;;
      --out) out=$2; shift 2 ;;
      --put) puts+=("$2"); shift 2 ;;
      --cpu) cpu=$2; shift 2 ;;
      --timeout) timeout=$2; shift 2 ;;
      --mem) mem=$2; shift 2 ;;
      --smp) smp=$2; shift 2 ;;
      --disk-mib) disk=$2; shift 2 ;;
      --live) live=1; shift ;;
      *) die "run: unknown argument '$1' (see the usage at the top of tools/fce/fce.sh)" ;;
    esac
  done
  [ -n "$image" ] && [ -n "$script" ] && [ -n "$out" ] || die "run: --image, --script and --out are required"
  [ -f "${image}/vmlinuz" ] && [ -f "${image}/initrd.cpio" ] ||
    die "run: ${image} has no vmlinuz and initrd.cpio; build it with: tools/fce/fce.sh image --out ${image}"
  [ -f "$script" ] || die "run: --script ${script} does not exist"
  case $cpu in cortex-a72 | cortex-a76 | max) ;; *) die "run: --cpu ${cpu}: expected cortex-a72, cortex-a76 or max" ;; esac
  local n
  for n in "$timeout" "$mem" "$smp" "$disk"; do
    [[ "$n" =~ ^[1-9][0-9]*$ ]] || die "run: '${n}' is not a positive whole number"
  done
  need_tools qemu-system-aarch64 cpio tar timeout
  prepare_out "$out"
  out=$(cd "$out" && pwd)

  work=$(mktemp -d)
  trap 'rm -rf "${work:-}"' EXIT
  mkdir -p "${work}/tree/guest"
  cp "$script" "${work}/tree/guest/run.sh"
  local p
  for p in "${puts[@]}"; do
    stage_put "$p" "${work}/tree"
  done
  # Linux unpacks concatenated newc archives in order, so the guest's files are laid over the base.
  {
    cat "${image}/initrd.cpio"
    (cd "${work}/tree" && find . | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet)
  } >"${work}/initrd"
  truncate -s "${disk}M" "${work}/results.img"

  local console="${out}/console.log" start end rc=0
  start=$(date +%s.%N)
  # The result disk is raw virtio-blk: the guest writes a tar to it with no filesystem, and the
  # host reads it with tar, without privileges or loop devices.
  local qemu=(qemu-system-aarch64 -M virt -cpu "$(qemu_cpu "$cpu")" -m "$mem" -smp "$smp"
    -display none -monitor none -serial stdio -nic none -no-reboot
    -kernel "${image}/vmlinuz" -initrd "${work}/initrd"
    -append "console=ttyAMA0 rdinit=/init quiet panic=-1"
    -drive "file=${work}/results.img,if=none,format=raw,id=results"
    -device virtio-blk-device,drive=results)
  if [ -n "$live" ]; then
    timeout -k 5 "$timeout" "${qemu[@]}" </dev/null | tee "$console" || rc=$?
  else
    timeout -k 5 "$timeout" "${qemu[@]}" </dev/null >"$console" 2>&1 || rc=$?
  fi
  end=$(date +%s.%N)
  local seconds
  seconds=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')

  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
    write_summary "$out" "$cpu" "$seconds" null
    echo "fce: the board did not power off within ${timeout} s and was killed; console: ${console}" >&2
    exit 124
  fi
  local status
  status=$(tr -d '\r' <"$console" | sed -n 's/^fce: guest script exit status \([0-9]*\)$/\1/p' | tail -n 1)
  if [ -z "$status" ]; then
    write_summary "$out" "$cpu" "$seconds" null
    echo "fce: the board stopped without reporting the guest script's exit status (qemu exit ${rc}); last console lines:" >&2
    tail -n 20 "$console" | sed 's/^/  | /' >&2
    exit 125
  fi
  write_summary "$out" "$cpu" "$seconds" "$status"
  tar -xf "${work}/results.img" -C "$out" --exclude=./console.log --exclude=./fce-run.json ||
    die "run: could not read the result disk as a tar (guest script exit status ${status}; console: ${console})"
  echo "fce: board ran ${seconds} s from boot to power-off (cpu ${cpu}); guest script exit status ${status}; results in ${out}" >&2
  exit "$status"
}

# QEMU's architected pointer-authentication hash (QARMA) makes `max` boot about four times slower
# under TCG; its implementation-defined one is as good for running code that uses pauth.
qemu_cpu() {
  case $1 in max) echo max,pauth-impdef=on ;; *) echo "$1" ;; esac
}

write_summary() {
  printf '{"cpu": "%s", "seconds": %s, "exit_status": %s}\n' "$2" "$3" "$4" >"$1/fce-run.json"
}

case ${1:-} in
  image) shift; cmd_image "$@" ;;
  run) shift; cmd_run "$@" ;;
  *) die "usage: fce.sh image [--out DIR] ... | fce.sh run --image DIR --script FILE --out DIR ... (see tools/fce/fce.sh)" ;;
esac

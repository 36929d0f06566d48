#include "tools/stream/socketcan_link.h"

#include <stdexcept>

namespace acas::offline {

void open_socketcan(platform::SocketCanTransport& transport, const std::string& interface,
                    std::span<const platform::CanFilter> filters) {
  const platform::TransportStatus status = transport.open(interface.c_str(), filters);
  const std::string where = "--can " + interface + ": ";
  const platform::OsError& os = transport.os_error();
  const std::string call =
      os.error == 0 ? std::string() : std::string(" (") + os.call + ": " + os.text() + ")";
  switch (status) {
    case platform::TransportStatus::kOk:
      return;
    case platform::TransportStatus::kUnavailable:
      throw std::runtime_error(
          where + "this kernel has no SocketCAN" + call +
          "; run the flight-computer emulator (tools/fce), or on a Linux host load CAN with "
          "`sudo modprobe vcan` and bring up vcan0 with tools/vcan-up.sh");
    case platform::TransportStatus::kNoSuchInterface:
      throw std::runtime_error(where + "no such CAN interface" + call +
                               "; create it (tools/vcan-up.sh makes vcan0) or name another");
    case platform::TransportStatus::kInterfaceDown:
      throw std::runtime_error(where +
                               "the interface is down; bring it up with `sudo ip link set " +
                               interface + " up`");
    case platform::TransportStatus::kBadArgument:
      throw std::runtime_error(where + "not a usable interface name (1..15 characters)");
    default:
      throw std::runtime_error(where + to_string(status) + call);
  }
}

}  // namespace acas::offline

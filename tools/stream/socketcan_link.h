// Opening the SocketCAN interface of `acas stream` and `acas replay`, with one line that says
// what to do when it is not there: a kernel without CAN (this build host's), an interface that
// does not exist or is down.
#pragma once

#include <span>
#include <string>

#include "runtime/platform/linux/frame_transport.h"
#include "runtime/platform/linux/socketcan_transport.h"

namespace acas::offline {

// Opens `transport` on `interface` with `filters`; throws std::runtime_error naming the
// interface, the reason (with the failed system call) and the remedy.
void open_socketcan(platform::SocketCanTransport& transport, const std::string& interface,
                    std::span<const platform::CanFilter> filters);

}  // namespace acas::offline

// can_probe IFACE: sends one classic CAN frame with a 29-bit identifier on IFACE from one raw
// socket and receives it on another that filters for exactly that identifier (CAN_RAW_FILTER),
// with error frames enabled as the flight binary has them. Exits 0 when the frame came back
// unchanged, 1 with one line on stderr otherwise. Built static with the cross toolchain, it shows
// on the emulated board that a program of ours can use SocketCAN on vcan0.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace {

constexpr canid_t kProbeId = 0x18DAF110U;
constexpr int kReceiveTimeoutMs = 2000;

int fail(const char* what) {
  std::fprintf(stderr, "can_probe: %s: %s\n", what, std::strerror(errno));
  return 1;
}

// A bound raw CAN socket, or -1 (errno set).
int open_bound(const char* iface) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0)
    return -1;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(iface));
  if (addr.can_ifindex == 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: can_probe IFACE\n");
    return 2;
  }
  const char* iface = argv[1];
  const int rx = open_bound(iface);
  if (rx < 0)
    return fail("receiving socket");
  const can_filter filter{kProbeId | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
  const can_err_mask_t errors = CAN_ERR_MASK;
  if (setsockopt(rx, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) != 0 ||
      setsockopt(rx, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) {
    return fail("setsockopt");
  }
  const int tx = open_bound(iface);
  if (tx < 0)
    return fail("sending socket");

  can_frame sent{};
  sent.can_id = kProbeId | CAN_EFF_FLAG;
  sent.len = 8;
  for (unsigned char i = 0; i < 8; ++i)
    sent.data[i] = static_cast<unsigned char>(0xA0U + i);
  if (write(tx, &sent, sizeof sent) != static_cast<ssize_t>(sizeof sent))
    return fail("write");

  pollfd p{rx, POLLIN, 0};
  const int ready = poll(&p, 1, kReceiveTimeoutMs);
  if (ready < 0)
    return fail("poll");
  if (ready == 0) {
    std::fprintf(stderr, "can_probe: no frame came back on %s within %d ms\n", iface,
                 kReceiveTimeoutMs);
    return 1;
  }
  can_frame got{};
  if (read(rx, &got, sizeof got) != static_cast<ssize_t>(sizeof got))
    return fail("read");
  if (got.can_id != sent.can_id || got.len != sent.len ||
      std::memcmp(got.data, sent.data, 8) != 0) {
    std::fprintf(stderr, "can_probe: received frame %08X [%u] differs from the one sent\n",
                 got.can_id, got.len);
    return 1;
  }
  std::printf("can_probe: frame %08X [8] went round on %s\n", kProbeId, iface);
  close(tx);
  close(rx);
  return 0;
}

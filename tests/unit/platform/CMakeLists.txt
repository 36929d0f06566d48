# Linux platform layer: both transports, the cycle timer, the event loop (host and qemu-user).
acas_add_test(platform_linux_test
  SOURCES unix_transport_test.cc socketcan_transport_test.cc cycle_timer_test.cc
          event_loop_test.cc
  LIBS acas_platform_linux
  LABELS runtime)

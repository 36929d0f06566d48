add_subdirectory(harness)
# The track streamer, a ground-side program on the Linux platform's CAN transports.
if(TARGET acas_platform_linux)
  add_subdirectory(stream)
endif()
add_subdirectory(acas)
if(ACAS_BUILD_BENCH AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(bench)
endif()

# Flight code. Nothing here may depend on offline/ or tools/.

# --- mlp: the int8 engine and its kernels -------------------------------------------------------
set(ACAS_MLP_SOURCES
  core/mlp/engine.cc
  core/mlp/dispatch.cc
  core/mlp/kernels/reference/reference_kernel.cc)

# Each optimized kernel is compiled for its own instruction set; dispatch only calls it after
# the CPU has been checked, so the rest of the binary stays baseline.
# x86-64: the kernel files are compiled with the baseline flags and enable AVX2 / AVX-512 only
# for their own internal-linkage SIMD code (#pragma GCC target after all includes), so no inline
# function or template they emit out of line (a weak symbol the linker may pick for any caller)
# can contain wide instructions. A per-file -mavx* flag would not guarantee that.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND ACAS_MLP_SOURCES
    core/mlp/kernels/avx2/avx2_kernel.cc
    core/mlp/kernels/avx512vnni/avx512vnni_kernel.cc)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  list(APPEND ACAS_MLP_SOURCES
    core/mlp/kernels/neon/neon_kernel.cc
    core/mlp/kernels/neon_dot/neon_dot_kernel.cc)
  set_source_files_properties(core/mlp/kernels/neon_dot/neon_dot_kernel.cc
    PROPERTIES COMPILE_OPTIONS "-march=armv8.2-a+dotprod")
endif()

add_library(acas_mlp STATIC ${ACAS_MLP_SOURCES})
target_include_directories(acas_mlp PUBLIC ${PROJECT_SOURCE_DIR})
acas_runtime_target(acas_mlp)

# --- blob: verifier and loader of signed weight blobs --------------------------------------------
add_library(acas_blob STATIC
  core/blob/crc32c.cc
  core/blob/blob_format.cc
  core/blob/blob_loader.cc
  core/blob/signature.cc)
target_include_directories(acas_blob PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_blob PUBLIC acas_mlp acas_lookahead acas_sodium)
acas_runtime_target(acas_blob)

# --- advisory: the nine actions and the state the advisory logic carries between cycles ----------
add_library(acas_advisory STATIC core/advisory/advisory_state.cc)
target_include_directories(acas_advisory PUBLIC ${PROJECT_SOURCE_DIR})
acas_runtime_target(acas_advisory)

# --- obs: the 25-feature observation of one intruder (schemas/observation.md) --------------------
add_library(acas_obs STATIC core/obs/observation.cc)
target_include_directories(acas_obs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_obs PUBLIC acas_advisory)
acas_runtime_target(acas_obs)

# --- lookahead: the intruder projected ahead, a second row for the multi-threat rule ------------
add_library(acas_lookahead STATIC core/lookahead/lookahead.cc)
target_include_directories(acas_lookahead PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_lookahead PUBLIC acas_obs)
acas_runtime_target(acas_lookahead)

# --- can: the pure codec of schemas/acas.dbc (CRC-8, messages, rolling counter check) ------------
# Header-only dependencies on obs (bus resolution), advisory, blob and mlp (enumerations carried).
add_library(acas_can STATIC
  core/can/crc8.cc
  core/can/messages.cc
  core/can/codec.cc
  core/can/counter_check.cc)
target_include_directories(acas_can PUBLIC ${PROJECT_SOURCE_DIR})
acas_runtime_target(acas_can)

# --- tracks: the intruder track table (join, checks, coasting, drop) -----------------------------
add_library(acas_tracks STATIC core/tracks/track_table.cc)
target_include_directories(acas_tracks PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_tracks PUBLIC acas_can)
acas_runtime_target(acas_tracks)

# --- threat: the multi-threat rule (also the offline evaluator's per-row choice) -----------------
add_library(acas_threat STATIC core/threat/multi_threat.cc)
target_include_directories(acas_threat PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_threat PUBLIC acas_mlp)
acas_runtime_target(acas_threat)

# --- fc: the flight core, free of I/O (modes, cycle, advisory and status frames) -----------------
add_library(acas_fc STATIC core/fc/flight_core.cc)
target_include_directories(acas_fc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_fc PUBLIC acas_tracks acas_threat acas_blob acas_lookahead acas_can)
acas_runtime_target(acas_fc)

# --- platform/linux: CAN transports (SocketCAN, Unix socket pair), timerfd, epoll loop -----------
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_library(acas_platform_linux STATIC
    platform/linux/frame_transport.cc
    platform/linux/socketcan_transport.cc
    platform/linux/unix_transport.cc
    platform/linux/cycle_timer.cc
    platform/linux/event_loop.cc
    platform/linux/monotonic_clock.cc)
  target_include_directories(acas_platform_linux PUBLIC ${PROJECT_SOURCE_DIR})
  acas_runtime_target(acas_platform_linux)
  # The transports are polymorphic and built without RTTI, so no typeinfo exists for UBSan's vptr
  # check in the RTTI-enabled code (tests, tools) that uses them.
  if(ACAS_SANITIZE)
    target_compile_options(acas_platform_linux INTERFACE -fno-sanitize=vptr)
  endif()
endif()

# --- the flight binary: acas-fc, and its loop (also driven in-process by tests and benchmarks) ---
if(TARGET acas_platform_linux)
  add_library(acas_flight_loop STATIC platform/linux/flight_loop.cc)
  target_include_directories(acas_flight_loop PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(acas_flight_loop PUBLIC acas_fc acas_platform_linux)
  acas_runtime_target(acas_flight_loop)

  add_executable(acas-fc platform/linux/acas_fc_main.cc)
  target_link_libraries(acas-fc PRIVATE acas_flight_loop)
  acas_runtime_target(acas-fc)
endif()

# Flight code. Nothing here may depend on offline/ or tools/.

# --- mlp: the int8 engine and its kernels -------------------------------------------------------
set(ACAS_MLP_SOURCES
  core/mlp/engine.cc
  core/mlp/dispatch.cc
  core/mlp/kernels/reference/reference_kernel.cc)

# Each optimized kernel is compiled for its own instruction set; dispatch only calls it after
# the CPU has been checked, so the rest of the binary stays baseline.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND ACAS_MLP_SOURCES
    core/mlp/kernels/avx2/avx2_kernel.cc
    core/mlp/kernels/avx512vnni/avx512vnni_kernel.cc)
  set_source_files_properties(core/mlp/kernels/avx2/avx2_kernel.cc
    PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(core/mlp/kernels/avx512vnni/avx512vnni_kernel.cc
    PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512vl;-mavx512vnni")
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
target_link_libraries(acas_blob PUBLIC acas_mlp acas_sodium)
acas_runtime_target(acas_blob)

# Mixed-precision (bf16 in, fp32 sums) matrix products for the learner's mixed-precision mode.
add_library(acas_gemm STATIC bf16_gemm.cc)
target_include_directories(acas_gemm PUBLIC ${PROJECT_SOURCE_DIR})
acas_project_target(acas_gemm)

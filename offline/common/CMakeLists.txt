add_library(acas_offline_common STATIC atomic_file.cc csv_rows.cc progress.cc provenance_path.cc
  utc_time.cc)
target_include_directories(acas_offline_common PUBLIC ${PROJECT_SOURCE_DIR})
acas_project_target(acas_offline_common)

# SHA-256 as hex text (libsodium through the flight code's blob library, so that offline hashes
# and the blob's digest are the same function).
add_library(acas_digest STATIC digest.cc)
target_link_libraries(acas_digest PUBLIC acas_offline_common PRIVATE acas_blob)
acas_project_target(acas_digest)

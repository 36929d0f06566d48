add_library(acas_offline_common STATIC atomic_file.cc csv_rows.cc progress.cc)
target_include_directories(acas_offline_common PUBLIC ${PROJECT_SOURCE_DIR})
acas_project_target(acas_offline_common)

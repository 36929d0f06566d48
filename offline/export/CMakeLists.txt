add_library(acas_export STATIC
  signing_key.cc
  blob_writer.cc
  exporter.cc)
target_include_directories(acas_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_export PUBLIC acas_eval acas_quantize acas_blob acas_offline_common acas_sodium)
acas_project_target(acas_export)

# The NNet text format (the public ACAS Xu networks): importer into a FloatMlp, and writer.
add_library(acas_nnet STATIC nnet_reader.cc nnet_writer.cc)
target_include_directories(acas_nnet PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_nnet PUBLIC acas_model PRIVATE acas_offline_common)
acas_project_target(acas_nnet)

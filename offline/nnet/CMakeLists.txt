# Importer of the NNet text format (the public ACAS Xu networks) into a FloatMlp.
add_library(acas_nnet STATIC nnet_reader.cc)
target_include_directories(acas_nnet PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_nnet PUBLIC acas_model)
acas_project_target(acas_nnet)

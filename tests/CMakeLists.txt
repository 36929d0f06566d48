add_library(acas_test_support STATIC support/random_network.cc)
target_include_directories(acas_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_test_support PUBLIC acas_quantize acas_mlp)
acas_project_target(acas_test_support)

add_subdirectory(unit)
add_subdirectory(integration)

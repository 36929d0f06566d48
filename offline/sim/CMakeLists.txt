# The encounter simulator: dynamics, encounters and their files, the paper's uniform generator,
# and the closed loop that flies an encounter one advisory at a time through the flight code's
# observation and advisory state.
add_library(acas_sim STATIC
  dynamics.cc
  encounter.cc
  encounter_file.cc
  closed_loop.cc
  encounter_source.cc
  uniform_generator.cc
  config_json.cc)
target_include_directories(acas_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_sim PUBLIC acas_lookahead acas_advisory acas_model acas_offline_common
  nlohmann_json::nlohmann_json)
acas_project_target(acas_sim)

# What tests, benchmarks and the soak drive the flight code with from the ground side: random
# networks of a given shape, the bus's senders, and the real flight loop run in-process on a
# socket pair (README.md). Benchmarks link these, never tests/.
add_library(acas_random_network STATIC random_network.cc)
target_include_directories(acas_random_network PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_random_network PUBLIC acas_quantize acas_mlp)
acas_project_target(acas_random_network)

add_library(acas_bus_inputs STATIC input_sender.cc)
target_link_libraries(acas_bus_inputs PUBLIC acas_can acas_obs)
acas_project_target(acas_bus_inputs)

if(TARGET acas_flight_loop)
  find_package(Threads REQUIRED)
  add_library(acas_loop_driver STATIC loop_driver.cc loop_setup.cc)
  target_link_libraries(acas_loop_driver PUBLIC acas_flight_loop acas_bus_inputs acas_export
    Threads::Threads)
  acas_project_target(acas_loop_driver)
endif()

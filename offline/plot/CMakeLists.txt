# Pictures of policies and training runs, drawn with cairo (PNG and SVG). Optional: without cairo
# (and always in the cross-build, whose static link has no cairo for the target) the library is
# not built and the acas CLI has no `plot` subcommand.
if(CMAKE_CROSSCOMPILING)
  # The host's pkg-config would report the host's cairo, which cannot link into a target binary.
  return()
endif()
find_package(PkgConfig QUIET)
if(NOT PKG_CONFIG_FOUND)
  message(STATUS "acas_plot: pkg-config not found, `acas plot` is not built")
  return()
endif()
pkg_check_modules(CAIRO QUIET IMPORTED_TARGET cairo)
if(NOT CAIRO_FOUND)
  message(STATUS "acas_plot: cairo not found (libcairo2-dev), `acas plot` is not built")
  return()
endif()

add_library(acas_plot STATIC canvas.cc policy_plot.cc line_chart.cc encounter_plot.cc)
target_include_directories(acas_plot PUBLIC ${PROJECT_SOURCE_DIR})
# canvas.h hands out the cairo context, so cairo's headers are part of the interface.
target_link_libraries(acas_plot PUBLIC acas_eval PkgConfig::CAIRO
  PRIVATE acas_offline_common nlohmann_json::nlohmann_json)
acas_project_target(acas_plot)

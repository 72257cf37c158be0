# tools/: the gvo CLI, scenario parsing, dataset writing, evaluation and reports.
gvo_add_library(gvo_tools
  SOURCES csv.cc yaml_util.cc scenario.cc dataset.cc simulate.cc error_budget.cc estimate.cc
  DEPS gvo_vo gvo_estimator gvo_sim gvo_camera gvo_gnss gvo_common yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(gvo_tools PRIVATE
  GVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GVO_VERSION="${GVO_VERSION_STRING}")

add_executable(gvo gvo_main.cc)
target_link_libraries(gvo PRIVATE gvo_tools)

add_executable(gnss_error_budget gnss_error_budget_main.cc)
target_link_libraries(gnss_error_budget PRIVATE gvo_tools)

if(GVO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(gnss_emulator_benchmark bench/gnss_emulator_benchmark.cc)
  target_link_libraries(gnss_emulator_benchmark PRIVATE gvo_tools benchmark::benchmark)
endif()

# Evaluation library (`gvo evaluate`) and its PNG plots.
find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d)
target_sources(gvo_tools PRIVATE
  eval/truth.cc eval/estimate_folder.cc eval/metrics.cc eval/report.cc evaluate.cc
  plot.cc run.cc mc_stats.cc jobs.cc sweep.cc compare.cc gnss_stats.cc gnss_compare.cc stereo_folder.cc estimate_vo.cc
  stereo_pipeline.cc paper_report.cc gates.cc tune.cc)
target_link_libraries(gvo_tools PUBLIC ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(gvo_tools SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

if(GVO_BUILD_BENCHMARKS)
  add_executable(tdcp_benchmark bench/tdcp_benchmark.cc)
  target_link_libraries(tdcp_benchmark PRIVATE gvo_tools benchmark::benchmark)
  target_compile_definitions(tdcp_benchmark PRIVATE GVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_executable(stereo_render_benchmark bench/stereo_render_benchmark.cc)
  target_link_libraries(stereo_render_benchmark PRIVATE gvo_camera gvo_sim benchmark::benchmark)
endif()

add_executable(gvo_accuracy_study accuracy_study_main.cc)
target_link_libraries(gvo_accuracy_study PRIVATE gvo_tools)

add_executable(gvo_error_study error_study_main.cc)
target_link_libraries(gvo_error_study PRIVATE gvo_tools)

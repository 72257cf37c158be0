# bench/: Google Benchmark binaries for the speed figures.
add_executable(gnss_emulator_benchmark gnss_emulator_benchmark.cc)
target_link_libraries(gnss_emulator_benchmark PRIVATE gvo_simulate benchmark::benchmark)

add_executable(tdcp_benchmark tdcp_benchmark.cc)
target_link_libraries(tdcp_benchmark PRIVATE gvo_simulate gvo_estimator benchmark::benchmark)
target_compile_definitions(tdcp_benchmark PRIVATE GVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(stereo_render_benchmark stereo_render_benchmark.cc)
target_link_libraries(stereo_render_benchmark PRIVATE gvo_camera gvo_sim benchmark::benchmark)

# studies/: long experiments outside the test suite (the scripts beside them call gvo).
add_executable(gnss_error_budget gnss_error_budget_main.cc)
target_link_libraries(gnss_error_budget PRIVATE gvo_gnss_quality)

add_executable(gvo_accuracy_study accuracy_study_main.cc)
target_link_libraries(gvo_accuracy_study PRIVATE gvo_pipeline)

add_executable(gvo_error_study error_study_main.cc)
target_link_libraries(gvo_error_study PRIVATE gvo_pipeline)

add_executable(gvo_stereo_scale_check stereo_scale_check_main.cc)
target_link_libraries(gvo_stereo_scale_check PRIVATE gvo_dataset gvo_vo)

add_executable(gvo_image_dither image_dither_main.cc)
target_link_libraries(gvo_image_dither PRIVATE gvo_dataset)

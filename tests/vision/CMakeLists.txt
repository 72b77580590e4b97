cdemo_add_test(NAME vision_test
  SOURCES camera_test.cpp renderer_test.cpp free_space_test.cpp perception_test.cpp alloc_counter.cpp
    ball_detector_test.cpp ball_filter_test.cpp
  LIBS cdemo_vision cdemo_renderer cdemo_util opencv::imgcodecs
  LABELS vision
  TIMEOUT 120)

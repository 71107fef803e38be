if(NOT TARGET trackbench_render)
  return()
endif()
find_package(PNG REQUIRED)
trackbench_add_test(render_tests
  SOURCES settings_test.cpp camera_test.cpp mesh_test.cpp renderer_test.cpp recorder_test.cpp text_test.cpp scene_motion_test.cpp polyline_test.cpp image_test.cpp
  LIBS trackbench_render PNG::PNG)

# The pictures through the CLI (trackbench compare --frames), decoded and searched for labels.
if(TARGET trackbench)
  trackbench_add_test(render_cli_tests SOURCES render_cli_test.cpp ground_render_test.cpp LIBS trackbench_render PNG::PNG)
  add_dependencies(render_cli_tests trackbench)
  trackbench_test_built_files(render_cli_tests TRACKBENCH_EXE trackbench)

  # report.html of Table I and of an experiment in headless Chromium: no console message, and a
  # screenshot showing the table, the plots and the pictures. Exit 77: chromium or jinja2 missing.
  add_test(NAME render.report_browser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.py $<TARGET_FILE:trackbench>
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test-output/report_browser)
  set_tests_properties(render.report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

# The plot script on a synthetic run and comparison (the test writes its own fixtures).
add_test(NAME render.plot_script
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_script_test.py
                 ${PROJECT_SOURCE_DIR}/scripts/plot.py ${CMAKE_CURRENT_BINARY_DIR}/plot_test)
# Exit code 77: matplotlib is absent, reported as skipped with the reason on stdout.
set_tests_properties(render.plot_script PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

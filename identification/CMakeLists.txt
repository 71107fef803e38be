# Motor identification from logs (issue 10): least squares (ARX) then output-error refinement,
# the model in the paper's state basis. Eigen only: no Bullet, no YAML (the CLI writes the files).
trackbench_library(trackbench_identification identification
  csv_log.cpp
  identify.cpp
)
target_link_libraries(trackbench_identification PUBLIC trackbench_core)

# vantage_eval: what `vantage eval` makes of the missions it runs: statistics (Student t and
# normal distributions, confidence intervals, the paired t and Wilcoxon signed-rank tests),
# summary.json reading, results.csv and table.md, and the plots (OpenCV drawing). No DDS, no
# framework: the verb itself (apps/vantage/eval_command.cpp) runs the missions.
vantage_library(eval
  SOURCES
    src/statistics.cpp
    src/mission.cpp
    src/results_table.cpp
    src/plots.cpp
  PUBLIC_LIBS vantage::base opencv_core
  PRIVATE_LIBS opencv_imgproc opencv_imgcodecs
)

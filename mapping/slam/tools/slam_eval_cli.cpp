// Standalone entry point of the slam-eval tool (the vantage CLI calls slam_eval_main too).
#include "slam_eval.hpp"

int main(int argc, char** argv) {
  return vantage::slam::slam_eval_main(argc, argv);
}

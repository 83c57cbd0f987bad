#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <vantage/perception/dnn_detector.hpp>

#include "tiny_onnx.hpp"

namespace vantage::perception {
namespace {

namespace fs = std::filesystem;

class DnnDetectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(VANTAGE_BINARY_DIR) / "test_tmp" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    model_ = dir_ / "tiny_yolo.onnx";
    testing::write_tiny_yolo_onnx(model_, kInput, kCell);
    names_ = dir_ / "names.txt";
    std::ofstream(names_) << "red\r\ngreen\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  DnnOptions tiny_options() const {
    DnnOptions o;
    o.model = model_;
    o.class_names = names_;
    o.output_format = DnnOutputFormat::kYolo;
    o.input_width = kInput;
    o.input_height = kInput;
    o.pixel_scale = 1.0 / 255.0;
    o.confidence_threshold = 0.5;
    return o;
  }

  static constexpr int kInput = 32;
  static constexpr int kCell = 8;
  fs::path dir_, model_, names_;
};

TEST_F(DnnDetectorTest, SelfBuiltOnnxNetworkLoadsRunsAndDecodesBoxes) {
  auto detector = DnnDetector::create(tiny_options());
  ASSERT_TRUE(detector.has_value()) << detector.error().message;
  EXPECT_EQ(detector->class_names(), (std::vector<std::string>{"red", "green"}));

  // A 64x64 frame is resized to the 32x32 input: network cells of 8 px are 16 px frame cells.
  cv::Mat frame_rgb(64, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(frame_rgb, cv::Rect(16, 32, 16, 16), cv::Scalar(255, 0, 0), cv::FILLED);  // red
  cv::rectangle(frame_rgb, cv::Rect(48, 0, 16, 16), cv::Scalar(0, 255, 0), cv::FILLED);   // green
  DetectorFrame frame;
  frame.rgb = frame_rgb;
  auto dets = detector->detect(frame);
  ASSERT_TRUE(dets.has_value()) << dets.error().message;
  // Objectness is the red channel, so only the red cell scores: 1 * 1.
  ASSERT_EQ(dets->size(), 1u);
  const Detection& d = dets->front();
  EXPECT_EQ(d.class_name, "red");
  EXPECT_EQ(d.class_id, 0);
  EXPECT_NEAR(d.score, 1.0, 1e-5);
  EXPECT_NEAR(d.box.x_min, 16.0, 1e-4);
  EXPECT_NEAR(d.box.y_min, 32.0, 1e-4);
  EXPECT_NEAR(d.box.width, 16.0, 1e-4);
  EXPECT_NEAR(d.box.height, 16.0, 1e-4);
  EXPECT_FALSE(d.has_mask());
}

TEST_F(DnnDetectorTest, EachCellReportsItsBestClass) {
  auto detector = DnnDetector::create(tiny_options());
  ASSERT_TRUE(detector.has_value());
  cv::Mat frame_rgb(32, 32, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(frame_rgb, cv::Rect(8, 8, 8, 8), cv::Scalar(255, 200, 0), cv::FILLED);
  DetectorFrame frame;
  frame.rgb = frame_rgb;
  auto dets = detector->detect(frame);
  ASSERT_TRUE(dets.has_value());
  // One row per cell: the best class only (red 1.0 beats green 0.78).
  ASSERT_EQ(dets->size(), 1u);
  EXPECT_EQ(dets->front().class_name, "red");
  EXPECT_NEAR(dets->front().box.center().x, 12.0, 1e-4);
}

TEST_F(DnnDetectorTest, MissingFilesAreSpecificErrors) {
  DnnOptions o = tiny_options();
  o.model = dir_ / "absent.onnx";
  auto r = DnnDetector::create(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kModelNotFound);
  EXPECT_NE(r.error().message.find("absent.onnx"), std::string::npos);

  o = tiny_options();
  o.config = dir_ / "graph.pbtxt";
  r = DnnDetector::create(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kConfigNotFound);

  o = tiny_options();
  o.class_names = dir_ / "coco.names";
  r = DnnDetector::create(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kClassNamesNotFound);

  o = tiny_options();
  o.class_names = dir_ / "empty.names";
  std::ofstream(o.class_names) << "\n\n";
  r = DnnDetector::create(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kClassNamesInvalid);
}

TEST_F(DnnDetectorTest, CorruptModelIsInvalidModel) {
  DnnOptions o = tiny_options();
  o.model = dir_ / "corrupt.onnx";
  std::ofstream(o.model, std::ios::binary) << "this is not a protobuf";
  auto r = DnnDetector::create(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kModelInvalid);
}

TEST_F(DnnDetectorTest, OptionsAndInputAreChecked) {
  DnnOptions o = tiny_options();
  o.confidence_threshold = 1.5;
  auto r = DnnDetector::create(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kInvalidOptions);

  auto detector = DnnDetector::create(tiny_options());
  ASSERT_TRUE(detector.has_value());
  auto no_image = detector->detect(DetectorFrame{});
  ASSERT_FALSE(no_image.has_value());
  EXPECT_EQ(no_image.error().code, DetectorError::kInvalidInput);
}

TEST(DnnDecodeTest, DetectionOutputRowsAreNormalisedCorners) {
  const float rows[3][7] = {{0, 3, 0.9f, 0.1f, 0.2f, 0.5f, 0.6f},
                            {0, 1, 0.2f, 0.0f, 0.0f, 1.0f, 1.0f},
                            {0, 2, 0.7f, 0.5f, 0.5f, 0.4f, 0.9f}};  // x2 < x1: dropped
  const int shape[4] = {1, 1, 3, 7};
  const cv::Mat blob(4, shape, CV_32F, const_cast<float*>(&rows[0][0]));
  auto raw = decode_outputs({blob}, DnnOutputFormat::kDetectionOutput, {300, 300}, {640, 480}, 0.3);
  ASSERT_TRUE(raw.has_value());
  ASSERT_EQ(raw->size(), 1u);
  EXPECT_EQ((*raw)[0].class_id, 3);
  EXPECT_NEAR((*raw)[0].score, 0.9, 1e-6);
  EXPECT_NEAR((*raw)[0].box.x_min, 64.0, 1e-4);
  EXPECT_NEAR((*raw)[0].box.y_min, 96.0, 1e-4);
  EXPECT_NEAR((*raw)[0].box.width, 256.0, 1e-4);
  EXPECT_NEAR((*raw)[0].box.height, 192.0, 1e-4);
}

TEST(DnnDecodeTest, YoloV8ColumnsAreCentreBoxesInInputPixels) {
  // [1, 4 + 2 classes, 2 candidates]
  const float data[6][2] = {{100, 10}, {50, 10}, {40, 4}, {20, 4}, {0.1f, 0.2f}, {0.8f, 0.1f}};
  const int shape[3] = {1, 6, 2};
  const cv::Mat blob(3, shape, CV_32F, const_cast<float*>(&data[0][0]));
  auto raw = decode_outputs({blob}, DnnOutputFormat::kYoloV8, {200, 100}, {400, 400}, 0.5);
  ASSERT_TRUE(raw.has_value());
  ASSERT_EQ(raw->size(), 1u);
  EXPECT_EQ((*raw)[0].class_id, 1);
  EXPECT_NEAR((*raw)[0].score, 0.8, 1e-6);
  EXPECT_NEAR((*raw)[0].box.x_min, (100 - 20) * 2.0, 1e-4);
  EXPECT_NEAR((*raw)[0].box.y_min, (50 - 10) * 4.0, 1e-4);
  EXPECT_NEAR((*raw)[0].box.width, 80.0, 1e-4);
  EXPECT_NEAR((*raw)[0].box.height, 80.0, 1e-4);
}

TEST(DnnDecodeTest, NormalisedYoloRowsScaleWithTheFrameAndUseClassScores) {
  const float row[7] = {0.5f, 0.5f, 0.25f, 0.5f, 0.3f, 0.1f, 0.6f};
  const cv::Mat blob(1, 7, CV_32F, const_cast<float*>(row));
  auto raw = decode_outputs({blob}, DnnOutputFormat::kYoloNormalized, {416, 416}, {800, 600}, 0.5);
  ASSERT_TRUE(raw.has_value());
  ASSERT_EQ(raw->size(), 1u);
  EXPECT_NEAR((*raw)[0].score, 0.6, 1e-6);
  EXPECT_NEAR((*raw)[0].box.width, 200.0, 1e-4);
  EXPECT_NEAR((*raw)[0].box.y_min, 150.0, 1e-4);
}

TEST(DnnDecodeTest, WrongOutputShapeIsInvalidModel) {
  const cv::Mat blob(2, 5, CV_32F, cv::Scalar(0));
  auto raw = decode_outputs({blob}, DnnOutputFormat::kDetectionOutput, {300, 300}, {300, 300}, 0.1);
  ASSERT_FALSE(raw.has_value());
  EXPECT_EQ(raw.error().code, DetectorError::kModelInvalid);
}

TEST(DnnDecodeTest, FinishAppliesThresholdPerClassNmsAndNames) {
  std::vector<RawDetection> raw = {{{0, 0, 100, 100}, 2, 0.9},
                                   {{5, 5, 100, 100}, 2, 0.8},    // same class, IoU 0.82
                                   {{5, 5, 100, 100}, 3, 0.7},    // other class: kept
                                   {{300, 300, 50, 50}, 2, 0.4},  // below threshold
                                   {{500, 0, 10, 10}, 9, 0.95}};  // beyond the names
  DnnOptions o;
  o.confidence_threshold = 0.5;
  o.nms_threshold = 0.4;
  o.class_id_offset = 1;
  const std::vector<std::string> names = {"person", "bicycle", "car"};
  const auto dets = finish_detections(raw, names, o);
  ASSERT_EQ(dets.size(), 3u);
  EXPECT_EQ(dets[0].class_name, "class_9");
  EXPECT_EQ(dets[1].class_name, "bicycle");
  EXPECT_NEAR(dets[1].score, 0.9, 1e-12);
  EXPECT_EQ(dets[2].class_name, "car");
}

}  // namespace
}  // namespace vantage::perception

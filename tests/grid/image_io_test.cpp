#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <vantage/grid/image_io.hpp>

namespace vantage::grid {
namespace {

class ImageIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() /
        ("vantage_image_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& bytes) {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
    return dir_ / name;
  }
  static std::string read_bytes(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  }
  std::filesystem::path dir_;
};

GreyImage random_image(int w, int h, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  GreyImage img(w, h);
  for (auto& p : img.pixels) p = static_cast<std::uint8_t>(rng() & 0xff);
  return img;
}

GreyImage from_mat(const cv::Mat& m) {
  GreyImage img(m.cols, m.rows);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) img.at(c, r) = m.at<std::uint8_t>(r, c);
  }
  return img;
}

TEST_F(ImageIoTest, BinaryPgmWithCommentsDecodesRowZeroAtTheTop) {
  std::string bytes = "P5\n# a comment\n3 # inline\n2\n255\n";
  bytes += std::string{'\x00', '\x7f', '\xff', '\x01', '\x02', '\x03'};
  auto img = read_grey_image(write("a.pgm", bytes));
  ASSERT_TRUE(img.has_value()) << img.error().message;
  EXPECT_EQ(img->width, 3);
  EXPECT_EQ(img->height, 2);
  EXPECT_EQ(img->pixels, (std::vector<std::uint8_t>{0, 127, 255, 1, 2, 3}));
  EXPECT_EQ(img->at(2, 0), 255);
  EXPECT_EQ(img->at(0, 1), 1);
}

TEST_F(ImageIoTest, AsciiPgmScalesMaxvalTo255) {
  // maxval 15: v -> round(v * 255 / 15) = 17 v.
  auto img = read_grey_image(write("a.pgm", "P2\n# CREATOR: hand\n2 2\n15\n0 15\n7\n  8\n"));
  ASSERT_TRUE(img.has_value()) << img.error().message;
  EXPECT_EQ(img->pixels, (std::vector<std::uint8_t>{0, 255, 119, 136}));
}

TEST_F(ImageIoTest, SixteenBitBinaryPgmIsBigEndianAndScaled) {
  std::string bytes = "P5 2 1 65535 ";
  bytes += std::string{'\xff', '\xff', '\x80', '\x00'};
  auto img = read_grey_image(write("a.pgm", bytes));
  ASSERT_TRUE(img.has_value()) << img.error().message;
  // 0x8000 * 255 / 65535 = 127.5019... -> 128.
  EXPECT_EQ(img->pixels, (std::vector<std::uint8_t>{255, 128}));
}

TEST_F(ImageIoTest, PgmRoundTripsInBothEncodings) {
  const GreyImage original = random_image(37, 11, 7);
  for (const PgmEncoding e : {PgmEncoding::kBinary, PgmEncoding::kAscii}) {
    const auto path = dir_ / (e == PgmEncoding::kBinary ? "b.pgm" : "a.pgm");
    ASSERT_TRUE(write_pgm(original, path, e, "CREATOR: test").has_value());
    const std::string bytes = read_bytes(path);
    EXPECT_EQ(bytes.substr(0, 3), e == PgmEncoding::kBinary ? "P5\n" : "P2\n");
    auto back = read_grey_image(path);
    ASSERT_TRUE(back.has_value()) << back.error().message;
    EXPECT_EQ(*back, original);
  }
}

TEST_F(ImageIoTest, AsciiPgmLinesStayWithinSeventyCharacters) {
  ASSERT_TRUE(write_pgm(GreyImage(100, 2, 200), dir_ / "a.pgm", PgmEncoding::kAscii).has_value());
  std::ifstream f(dir_ / "a.pgm");
  std::string line;
  while (std::getline(f, line)) EXPECT_LE(line.size(), 70u) << line;
}

TEST_F(ImageIoTest, OpenCvReadsTheFilesWeWrite) {
  const GreyImage original = random_image(23, 17, 3);
  ASSERT_TRUE(write_pgm(original, dir_ / "m.pgm").has_value());
  ASSERT_TRUE(write_png(original, dir_ / "m.png").has_value());
  for (const char* name : {"m.pgm", "m.png"}) {
    const cv::Mat m = cv::imread((dir_ / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(m.empty()) << name;
    ASSERT_EQ(m.type(), CV_8UC1) << name;
    EXPECT_EQ(from_mat(m), original) << name;
  }
}

TEST_F(ImageIoTest, EightBitGreyPngRoundTrips) {
  const GreyImage original = random_image(64, 9, 11);
  ASSERT_TRUE(write_png(original, dir_ / "m.png").has_value());
  EXPECT_EQ(read_bytes(dir_ / "m.png").substr(1, 3), "PNG");
  auto back = read_grey_image(dir_ / "m.png");
  ASSERT_TRUE(back.has_value()) << back.error().message;
  EXPECT_EQ(*back, original);
}

// OpenCV's IMREAD_GRAYSCALE is the behaviour the maps were read with before: every PNG layout
// it decodes must decode to the same pixels.
TEST_F(ImageIoTest, PngLayoutsDecodeAsOpenCvGreyscale) {
  cv::theRNG().state = 5;
  cv::Mat grey16(13, 21, CV_16UC1), colour(13, 21, CV_8UC3), colour_alpha(13, 21, CV_8UC4);
  cv::randu(grey16, 0, 65536);
  cv::randu(colour, 0, 256);
  cv::randu(colour_alpha, 0, 256);
  const std::vector<std::pair<std::string, cv::Mat>> cases = {
      {"grey16.png", grey16}, {"colour.png", colour}, {"colour_alpha.png", colour_alpha}};
  for (const auto& [name, mat] : cases) {
    const std::string path = (dir_ / name).string();
    ASSERT_TRUE(cv::imwrite(path, mat)) << name;
    const cv::Mat expected = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(expected.empty());
    auto ours = read_grey_image(path);
    ASSERT_TRUE(ours.has_value()) << ours.error().message;
    EXPECT_EQ(*ours, from_mat(expected)) << name;
  }
}

TEST_F(ImageIoTest, ShippedMapImagesDecodeAsOpenCvGreyscale) {
  const std::filesystem::path root(VANTAGE_SOURCE_DIR);
  std::vector<std::filesystem::path> files;
  for (const auto& dir : {root / "config/worlds", root / "tests/data/maps", root / "tests/data"}) {
    if (!std::filesystem::exists(dir)) continue;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
      const auto ext = e.path().extension();
      if (ext == ".pgm" || ext == ".png") files.push_back(e.path());
    }
  }
  if (files.empty()) GTEST_SKIP() << "no shipped map images";
  for (const auto& f : files) {
    const cv::Mat expected = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(expected.empty()) << f;
    auto ours = read_grey_image(f);
    ASSERT_TRUE(ours.has_value()) << ours.error().message;
    EXPECT_EQ(*ours, from_mat(expected)) << f;
  }
}

TEST_F(ImageIoTest, TruncatedBinaryPgmIsCorrupt) {
  auto img = read_grey_image(write("t.pgm", "P5\n4 4\n255\n" + std::string(10, '\x10')));
  ASSERT_FALSE(img.has_value());
  EXPECT_EQ(img.error().code, ImageIoError::kCorrupt);
  EXPECT_NE(img.error().message.find("truncated"), std::string::npos) << img.error().message;
  EXPECT_NE(img.error().message.find("t.pgm"), std::string::npos) << img.error().message;
}

TEST_F(ImageIoTest, BadPgmHeadersAndValuesAreCorrupt) {
  for (const std::string& bytes :
       {std::string("P5\n0 4\n255\n"), std::string("P2\n2 1\n255\n1 x\n"),
        std::string("P2\n2 1\n100\n1 101\n"), std::string("P5\n2 2\n70000\n"),
        std::string("P2\n3 1\n255\n1 2\n"), std::string("P5")}) {
    auto img = read_grey_image(write("bad.pgm", bytes));
    ASSERT_FALSE(img.has_value()) << bytes;
    EXPECT_EQ(img.error().code, ImageIoError::kCorrupt) << bytes << ": " << img.error().message;
  }
}

TEST_F(ImageIoTest, CorruptPngIsCorrupt) {
  ASSERT_TRUE(write_png(random_image(40, 30, 1), dir_ / "m.png").has_value());
  const std::string good = read_bytes(dir_ / "m.png");
  // Cut inside the image data, and flip bytes inside it (the chunk CRC catches it).
  std::string flipped = good;
  for (std::size_t i = 60; i < 70; ++i) flipped[i] = static_cast<char>(~flipped[i]);
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::string>>{
           {"cut.png", good.substr(0, good.size() / 2)},
           {"flipped.png", flipped},
           {"header_only.png", good.substr(0, 8)}}) {
    auto img = read_grey_image(write(name, bytes));
    ASSERT_FALSE(img.has_value()) << name;
    EXPECT_EQ(img.error().code, ImageIoError::kCorrupt) << name;
    EXPECT_NE(img.error().message.find(name), std::string::npos) << img.error().message;
  }
}

TEST_F(ImageIoTest, OtherFormatsAndMissingFilesAreNamed) {
  auto other = read_grey_image(write("x.pgm", "GIF89a...."));
  ASSERT_FALSE(other.has_value());
  EXPECT_EQ(other.error().code, ImageIoError::kUnsupported);
  auto missing = read_grey_image(dir_ / "none.png");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ImageIoError::kOpen);
  EXPECT_NE(missing.error().message.find("none.png"), std::string::npos);
}

TEST_F(ImageIoTest, WritingIntoAMissingFolderFails) {
  auto w = write_png(GreyImage(2, 2), dir_ / "no" / "such" / "m.png");
  ASSERT_FALSE(w.has_value());
  EXPECT_EQ(w.error().code, ImageIoError::kWrite);
  auto e = write_pgm(GreyImage(), dir_ / "empty.pgm");
  ASSERT_FALSE(e.has_value());
  EXPECT_EQ(e.error().code, ImageIoError::kWrite);
}

}  // namespace
}  // namespace vantage::grid

// The client's side of a delivered frame: it is checked against the pixel
// format the job asked for, and its PNG is the same file whichever format
// the colours came in.
#include <doctest/doctest.h>

#include <cstring>

#include "client/frame_files.h"
#include "common/image_write.h"
#include "integration_files.h"

using namespace vrc;

namespace {

constexpr std::uint32_t kW = 3, kH = 2;
const std::vector<PixelColor> kPixels{{0.0f, 0.5f, 1.0f, 1.0f},  {2.0f, -1.0f, 0.25f, 0.5f}, {0.1f, 0.2f, 0.3f, 0.4f},
                                      {0.9f, 0.8f, 0.7f, 0.6f}, {0.5f, 0.5f, 0.5f, 0.5f},  {0.004f, 0.996f, 0.0f, 1.0f}};

proto::FrameDelivery delivery(PixelFormat format) {
  proto::FrameDelivery d;
  d.job = 1;
  d.frame = 7;
  d.width = kW;
  d.height = kH;
  d.pixel_format = static_cast<std::uint8_t>(format);
  d.colors.resize(kPixels.size() * bytes_per_pixel(format));
  for (std::size_t i = 0; i < kPixels.size(); ++i) encode_pixel(format, kPixels[i], &d.colors[i * bytes_per_pixel(format)]);
  d.owners.assign(kPixels.size(), 0);
  d.owners[5] = 1;
  const std::vector<std::uint32_t> cost{1, 2, 3, 4, 5, 6};
  d.weights.resize(cost.size() * 4);
  std::memcpy(d.weights.data(), cost.data(), cost.size() * sizeof(std::uint32_t));
  return d;
}

}  // namespace

TEST_CASE("a delivery in another pixel format than the job's, or of the wrong size, is refused with the reason") {
  const auto rgb8 = delivery(PixelFormat::Rgb8);
  CHECK(cli::check_delivery(rgb8, PixelFormat::Rgb8).empty());
  CHECK(cli::check_delivery(rgb8, PixelFormat::RgbaF32) == "pixel format 0 where 1 was asked for");
  auto short_colours = rgb8;
  short_colours.colors.pop_back();
  CHECK(cli::check_delivery(short_colours, PixelFormat::Rgb8) == "17 colour bytes for 6 pixels");
  auto relabelled = delivery(PixelFormat::RgbaF32);
  relabelled.pixel_format = 0;  // float bytes that claim to be 8-bit
  CHECK(cli::check_delivery(relabelled, PixelFormat::Rgb8) == "96 colour bytes for 6 pixels");
  test::ScratchDir dir("frame-files");
  CHECK_THROWS_WITH(cli::write_frame_files(dir.path(), relabelled, PixelFormat::Rgb8),
                    "frame 7 from the master is malformed: 96 colour bytes for 6 pixels");
}

TEST_CASE("frame_NNNN.png is the same file from 8-bit and from float colours, and the same as vrc render's") {
  test::ScratchDir dir("frame-files");
  Image img;
  img.width = kW;
  img.height = kH;
  img.pixels = kPixels;
  const std::string reference = dir.file("reference.png");
  write_color_image(reference, img);
  const auto png = test::file_bytes(reference);

  const std::filesystem::path a = dir.path() / "rgb8", b = dir.path() / "float";
  std::filesystem::create_directories(a);
  std::filesystem::create_directories(b);
  const cli::FrameFiles from_rgb8 = cli::write_frame_files(a, delivery(PixelFormat::Rgb8), PixelFormat::Rgb8);
  const cli::FrameFiles from_float = cli::write_frame_files(b, delivery(PixelFormat::RgbaF32), PixelFormat::RgbaF32);
  CHECK(from_rgb8.frame == (a / "frame_0007.png").string());
  CHECK(from_rgb8.exr.empty());
  CHECK(from_float.exr == (b / "frame_0007.exr").string());
  CHECK(test::file_bytes(from_rgb8.frame) == png);
  CHECK(test::file_bytes(from_float.frame) == png);
  CHECK(test::file_bytes(from_rgb8.weights) == test::file_bytes(from_float.weights));
  CHECK(test::file_bytes(from_rgb8.ownership) == test::file_bytes(from_float.ownership));
}

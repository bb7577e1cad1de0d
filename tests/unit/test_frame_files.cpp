// The client's side of a delivered frame: it is checked against the pixel
// format the job asked for, and its PNG is the same file whichever format
// the colours came in.
#include <doctest/doctest.h>

#include <cstring>

#include "client/frame_files.h"
#include "client/ownership_image.h"
#include "common/image/image_read.h"
#include "common/image/image_write.h"
#include "tests/support/integration_files.h"

using namespace vrc;

namespace {

constexpr std::uint32_t kW = 3, kH = 2;
const std::vector<PixelColor> kPixels{{0.0f, 0.5f, 1.0f, 1.0f}, {2.0f, -1.0f, 0.25f, 0.5f},
                                      {0.1f, 0.2f, 0.3f, 0.4f}, {0.9f, 0.8f, 0.7f, 0.6f},
                                      {0.5f, 0.5f, 0.5f, 0.5f}, {0.004f, 0.996f, 0.0f, 1.0f}};

const std::vector<std::uint32_t> kCost{1, 2, 3, 4, 5, 60000};

// The frame as vrc render holds it before writing.
Image rendered() {
  Image img;
  img.width = kW;
  img.height = kH;
  img.pixels = kPixels;
  return img;
}

cli::DeliveredFrame delivery(PixelFormat format) {
  cli::DeliveredFrame d;
  d.job = 1;
  d.frame = 7;
  d.width = kW;
  d.height = kH;
  d.pixel_format = static_cast<std::uint8_t>(format);
  d.colors.resize(kPixels.size() * bytes_per_pixel(format));
  for (std::size_t i = 0; i < kPixels.size(); ++i)
    encode_pixel(format, kPixels[i], &d.colors[i * bytes_per_pixel(format)]);
  d.owners = {{0, 5, 0}, {5, 1, 1}};
  d.weights = kCost;
  return d;
}

// The owner positions of an ownership PNG, by the palette's colours.
std::vector<int> owner_positions(const std::string& png) {
  int w = 0, h = 0;
  const auto rgb = read_rgb8(png, &w, &h);
  std::vector<int> out;
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    int position = -1;
    for (std::uint32_t p = 0; p < cli::kOwnerColors && position < 0; ++p)
      if (cli::owner_color(p) == std::array{rgb[i], rgb[i + 1], rgb[i + 2]}) position = static_cast<int>(p);
    out.push_back(position);
  }
  return out;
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
  const std::string reference = dir.file("reference.png");
  write_color_image(reference, rendered());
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

TEST_CASE("a transparent background: an RGBA PNG of straight alpha, the same from 8-bit RGBA and float colours") {
  // Rendered over black, a pixel's colour is premultiplied: 0.25 at alpha 0.5 is 0.5 in the PNG.
  char px[4];
  encode_pixel(PixelFormat::Rgba8, {0.25f, 0.1f, 0.0f, 0.5f}, px);
  CHECK(std::vector<int>{px[0] & 255, px[1] & 255, px[2] & 255, px[3] & 255} == std::vector<int>{128, 51, 0, 128});
  encode_pixel(PixelFormat::Rgba8, {0.0f, 0.0f, 0.0f, 0.0f}, px);  // nothing hit: clear
  CHECK(std::vector<int>{px[0], px[1], px[2], px[3]} == std::vector<int>{0, 0, 0, 0});
  char rgb[3];
  encode_pixel(PixelFormat::Rgb8, {0.9f, 0.8f, 0.7f, 1.0f}, rgb);
  encode_pixel(PixelFormat::Rgba8, {0.9f, 0.8f, 0.7f, 1.0f}, px);  // opaque: the RGB PNG's bytes
  CHECK(std::memcmp(rgb, px, 3) == 0);
  CHECK((px[3] & 255) == 255);

  test::ScratchDir dir("frame-files-alpha");
  const std::string reference = dir.file("reference.png");
  write_color_image(reference, rendered(), nullptr, PixelFormat::Rgba8);
  const std::filesystem::path a = dir.path() / "rgba8", b = dir.path() / "float";
  std::filesystem::create_directories(a);
  std::filesystem::create_directories(b);
  const cli::FrameFiles from_rgba8 = cli::write_frame_files(a, delivery(PixelFormat::Rgba8), PixelFormat::Rgba8);
  const cli::FrameFiles from_float =
      cli::write_frame_files(b, delivery(PixelFormat::RgbaF32), PixelFormat::RgbaF32, nullptr, PixelFormat::Rgba8);
  CHECK(test::file_bytes(from_rgba8.frame) == test::file_bytes(reference));
  CHECK(test::file_bytes(from_float.frame) == test::file_bytes(reference));
  // Read back by another decoder: four channels, the alpha as rendered.
  int w = 0, h = 0;
  const std::vector<float> back = read_rgba_float(from_rgba8.frame, &w, &h);
  REQUIRE(back.size() == kPixels.size() * 4);
  for (std::size_t i = 0; i < kPixels.size(); ++i)
    CHECK(back[4 * i + 3] == doctest::Approx(kPixels[i].a).epsilon(0.003));
}

TEST_CASE("owner runs must tile the image in pixel order; weights come in 2 or 4 bytes") {
  const auto good = delivery(PixelFormat::Rgb8);
  const auto refusal = [&](auto change) {
    auto d = good;
    change(d);
    return cli::check_delivery(d, PixelFormat::Rgb8);
  };
  using D = cli::DeliveredFrame;
  CHECK(refusal([](D& d) {
          d.owners = {{0, 4, 0}, {3, 3, 1}};
        }) == "an owner run of pixels 3+3 where pixel 4 of 6 was due");
  CHECK(refusal([](D& d) {
          d.owners = {{0, 4, 0}, {5, 1, 1}};
        }) == "an owner run of pixels 5+1 where pixel 4 of 6 was due");
  CHECK(refusal([](D& d) {
          d.owners = {{0, 5, 0}, {5, 2, 1}};
        }) == "an owner run of pixels 5+2 where pixel 5 of 6 was due");
  CHECK(refusal([](D& d) {
          d.owners = {{0, 0, 0}, {0, 6, 1}};
        }) == "an owner run of pixels 0+0 where pixel 0 of 6 was due");
  CHECK(refusal([](D& d) {
          d.owners = {{5, 1, 1}, {0, 5, 0}};
        }) == "an owner run of pixels 5+1 where pixel 0 of 6 was due");
  CHECK(refusal([](D& d) { d.owners = {{0, 5, 0}}; }) == "owner runs cover 5 of 6 pixels");
  CHECK(refusal([](D& d) { d.owners.clear(); }) == "owner runs cover 0 of 6 pixels");
  // A count that would wrap a 32-bit sum past the image.
  CHECK(refusal([](D& d) {
          d.owners = {{0, 5, 0}, {5, 0xffffffffu, 1}};
        }) == "an owner run of pixels 5+4294967295 where pixel 5 of 6 was due");
  CHECK(refusal([](D& d) { d.weights.pop_back(); }) == "5 weights for 6 pixels");

  test::ScratchDir dir("frame-files");
  const std::filesystem::path narrow = dir.path();
  const cli::FrameFiles files = cli::write_frame_files(narrow, good, PixelFormat::Rgb8);
  CHECK(files.weights_max == 60000);
  // The runs expand to one owner a pixel.
  CHECK(owner_positions(files.ownership) == std::vector<int>{0, 0, 0, 0, 0, 1});
  auto three = good;
  three.owners = {{0, 1, 2}, {1, 2, 0}, {3, 3, 1}};
  CHECK(owner_positions(cli::write_frame_files(narrow, three, PixelFormat::Rgb8).ownership) ==
        std::vector<int>{2, 0, 0, 1, 1, 1});
  // Positions past a byte (a frame of thousands of slaves) take the palette's colours in turn.
  auto many = good;
  many.owners = {{0, 2, 300}, {2, 2, 4095}, {4, 2, 4096}};
  CHECK(owner_positions(cli::write_frame_files(narrow, many, PixelFormat::Rgb8).ownership) ==
        std::vector<int>{0, 0, 15, 15, 16, 16});
}

TEST_CASE("an orbit's files already in a folder are found, and nothing else is") {
  test::ScratchDir dir("job-files");
  for (const char* name : {"frame_0001.png", "frame_0012.exr", "ownership_0003.png", "weights_0003.png", "stats.json",
                           "notes.txt", "frame_1.png", "frame_0001.png.bak", "logs"})
    std::ofstream((dir.path() / name).string()) << "x";
  std::vector<std::string> found;
  for (const auto& p : cli::job_files_in(dir.path())) found.push_back(p.filename().string());
  CHECK(found == std::vector<std::string>{"frame_0001.png", "frame_0012.exr", "ownership_0003.png", "stats.json",
                                          "weights_0003.png"});
}

// An 8192 x 8192 image of a tiny volume, in a binary of its own so that the
// process's peak memory is this render's: the image's colours and costs (20
// bytes a pixel) and next to nothing else.
#include <doctest/doctest.h>

#include "common/render/ray_caster.h"
#include "common/render/render_stats.h"
#include "common/system/process_memory.h"
#include "tests/support/extreme_helpers.h"

using namespace vrc;

TEST_CASE("8192 x 8192 pixels of a 2x2x2 volume: the box's shadow where it should be, memory of the image alone") {
  constexpr int kSide = 8192;
  const BrickedVolume vol = make_bricks(constant_volume({2, 2, 2}, {1, 1, 1}, 5.0f), 32);
  // Orthographic along +y over 8 mm: the box [-0.5, 1.5] mm covers the pixels whose centres lie in it.
  Camera cam;
  cam.projection = Projection::Orthographic;
  cam.center = volume_center(vol.meta);
  cam.eye = cam.center - glm::dvec3{0, 20, 0};
  cam.up = {0, 0, 1};
  cam.ortho_height = 8.0;
  const FrameSetup f(vol.meta, test::constant_tf(test::kRgb, 1.0), test::unshaded_exact(), cam, kSide, kSide);
  const std::uint64_t before = peak_rss_bytes();
  const Image img = test::render_checked(f, vol.bricks, 0);
  const std::uint64_t pixels = static_cast<std::uint64_t>(kSide) * kSide;
  const std::uint64_t image_bytes = pixels * (sizeof(PixelColor) + sizeof(std::uint32_t));
  MESSAGE("peak RSS " << peak_rss_bytes() / (1 << 20) << " MiB, image " << image_bytes / (1 << 20) << " MiB");
  CHECK(peak_rss_bytes() < before + image_bytes + (std::uint64_t{64} << 20));
  // Pixel centres are at (x + 0.5) / 1024 mm from the view's edge; the box spans 2 mm, 2048 pixels, per axis.
  std::uint64_t hits = 0;
  bool inside_exact = true;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const PixelColor& p = img.pixels[static_cast<std::size_t>(y) * kSide + x];
      const bool hit = x >= 3072 && x < 5120 && y >= 3072 && y < 5120;
      hits += p.a > 0.0f;
      if (hit != (p.a == 1.0f) || (hit && p.g != static_cast<float>(test::kRgb.g)) || (!hit && p.a != 0.0f))
        inside_exact = false;
    }
  CHECK(hits == 2048ull * 2048ull);
  CHECK(inside_exact);
}

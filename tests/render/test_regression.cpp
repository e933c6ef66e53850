// Stored-image regression for three tiny scenes (tests/render/scenes/*.rib, 32x32), compared
// with idiff at testing.md's thresholds against tests/render/references/*.exr.
//
// To regenerate a reference (only after checking the new image by eye, e.g. converted with
// `oiiotool REF.exr --ch R,G,B --resize 256x256 -o /tmp/ref.png`), from the repository root:
//   for s in matte_sphere hair_strands transparent_hair; do
//     build/bin/render -q -o tests/render/references/$s.exr tests/render/scenes/$s.rib; done
// and say in tests/render/references/README.md which references changed and why.
#include <string>

#include "render_test_support.h"
#include "reyes/image_output.h"
#include "tests/reyes/image_compare.h"

namespace {

void checkAgainstReference(const std::string& name) {
  const std::string scene = std::string(RENDER_TEST_DIR) + "/scenes/" + name + ".rib";
  const std::string reference = std::string(RENDER_TEST_DIR) + "/references/" + name + ".exr";
  reyes::rib::Diagnostics diag;
  reyes::Scene scene_;
  REQUIRE(reyes::loadScene(scene, scene_, diag));
  INFO(diag.str());
  REQUIRE(diag.errorCount() == 0);
  reyes::RenderStats stats;
  const reyes::Framebuffer image = reyes::render(scene_, stats);
  CHECK(rtest::allFinite(image));

  rtest::TempDir dir;
  const std::string result = dir.file(name + ".exr");
  const reyes::ImageWriteResult written =
      reyes::writeImage(result, image, reyes::ImageMetadata::forCamera(scene_.camera));
  REQUIRE(written.ok());
  const reyes::test::ImageComparison c =
      reyes::test::compareImages(result, reference, {}, dir.file("diff.exr"));
  INFO(c.output);
  CHECK(c.passed);
}

}  // namespace

TEST_CASE("regression: perspective matte sphere", "[render][regression]") {
  checkAgainstReference("matte_sphere");
}

TEST_CASE("regression: hair strands lit from the eye", "[render][regression]") {
  checkAgainstReference("hair_strands");
}

TEST_CASE("regression: transparent strands overlapping", "[render][regression]") {
  checkAgainstReference("transparent_hair");
}

// Image output: EXR and PNG round trips through OpenImageIO, metadata, the crop's data window,
// failed writes that leave nothing behind, and the idiff regression helper.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "image_compare.h"
#include "reyes/camera.h"
#include "reyes/framebuffer.h"
#include "reyes/image_output.h"
#include "tests/temp_dir.h"

using namespace reyes;
namespace fs = std::filesystem;

namespace {

using ScratchDirectory = tests::TempDir;

struct ReadImage {
  OIIO::ImageSpec spec;
  std::vector<float> floats;
  std::vector<unsigned char> bytes;
};

ReadImage readImage(const std::string& path, OIIO::TypeDesc type,
                    const OIIO::ImageSpec* config = nullptr) {
  auto in = OIIO::ImageInput::open(path, config);
  INFO(OIIO::geterror());
  REQUIRE(in);
  ReadImage r;
  r.spec = in->spec();
  const size_t values = r.spec.image_pixels() * static_cast<size_t>(r.spec.nchannels);
  void* data;
  if (type == OIIO::TypeDesc::UINT8) {
    r.bytes.resize(values);
    data = r.bytes.data();
  } else {
    r.floats.resize(values);
    data = r.floats.data();
  }
  REQUIRE(in->read_image(0, 0, 0, r.spec.nchannels, type, data));
  return r;
}

Framebuffer gradient(int x0, int x1, int y0, int y1) {
  Framebuffer image(x0, x1, y0, y1);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      image.at(x, y) = {0.1f * x, 0.2f * y, -0.5f + 0.01f * x * y, 0.75f, 1.0f + x + 0.5f * y};
  return image;
}

ImageMetadata metadata() {
  ImageMetadata m;
  m.fullWidth = 16;
  m.fullHeight = 12;
  m.worldToCamera = Matrix4::translate({1, 2, 3}) * Matrix4::rotate(30, {0, 1, 0});
  m.worldToScreen = m.worldToCamera * Matrix4::scale({0.5f, 0.25f, 1});
  m.software = "hairreyes test";
  m.renderSeconds = 1.5f;
  return m;
}

void requireMatrix(const OIIO::ImageSpec& spec, const char* name, const Matrix4& expected) {
  const OIIO::ParamValue* p = spec.find_attribute(name, OIIO::TypeMatrix44);
  INFO(name);
  REQUIRE(p);
  const auto* m = static_cast<const float*>(p->data());
  for (int i = 0; i < 16; ++i)
    REQUIRE(m[i] == expected.m[i]);
}

float srgb(float v) {
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

}  // namespace

TEST_CASE("EXR: float RGBA and Z, the crop as data window, camera metadata", "[image]") {
  ScratchDirectory dir;
  Framebuffer image = gradient(3, 11, 2, 7);
  image.at(4, 3).z = std::numeric_limits<float>::infinity();
  image.at(5, 3).g = std::numeric_limits<float>::quiet_NaN();
  const ImageMetadata m = metadata();
  const std::string path = dir.file("crop.exr");

  const ImageWriteResult written = writeImage(path, image, m);
  INFO(written.error);
  REQUIRE(written.ok());
  CHECK(written.nonFiniteValues == 1);
  CHECK(dir.entries() == std::set<std::string>{"crop.exr"});

  const ReadImage r = readImage(path, OIIO::TypeDesc::FLOAT);
  CHECK(r.spec.x == 3);
  CHECK(r.spec.y == 2);
  CHECK(r.spec.width == 8);
  CHECK(r.spec.height == 5);
  CHECK(r.spec.full_x == 0);
  CHECK(r.spec.full_y == 0);
  CHECK(r.spec.full_width == 16);
  CHECK(r.spec.full_height == 12);
  REQUIRE(r.spec.nchannels == 5);
  int channel[5];
  const char* names[5] = {"R", "G", "B", "A", "Z"};
  for (int c = 0; c < 5; ++c) {
    channel[c] = r.spec.channelindex(names[c]);
    REQUIRE(channel[c] >= 0);
  }
  CHECK(r.spec.alpha_channel == channel[3]);
  CHECK(r.spec.z_channel == channel[4]);

  for (int y = 2; y < 7; ++y)
    for (int x = 3; x < 11; ++x) {
      const Pixel& p = image.at(x, y);
      const float* q = &r.floats[((y - 2) * 8 + (x - 3)) * 5];
      INFO("pixel " << x << ", " << y);
      CHECK(q[channel[0]] == p.r);
      CHECK(q[channel[1]] == (std::isfinite(p.g) ? p.g : 0.0f));
      CHECK(q[channel[2]] == p.b);
      CHECK(q[channel[3]] == p.a);
      CHECK(q[channel[4]] == (std::isfinite(p.z) ? p.z : std::numeric_limits<float>::max()));
    }

  requireMatrix(r.spec, "worldtocamera", m.worldToCamera);
  requireMatrix(r.spec, "worldtoscreen", m.worldToScreen);
  CHECK(r.spec.get_string_attribute("Software") == "hairreyes test");
  CHECK(r.spec.get_float_attribute("RenderTime") == 1.5f);
}

TEST_CASE("PNG: 8-bit sRGB, clamped, with unassociated alpha", "[image]") {
  ScratchDirectory dir;
  Framebuffer image(0, 5, 0, 1);
  image.at(0, 0) = {0.5f, 0.5f, 0.5f, 1, 1};
  image.at(1, 0) = {0.25f, 0.125f, 0, 0.5f, 1};  // premultiplied (0.5, 0.25, 0) at alpha 0.5
  image.at(2, 0) = {2, -1, 0.002f, 1, 1};
  image.at(3, 0) = {0.3f, 0.3f, 0.3f, 0, 1};  // glow without coverage: PNG cannot keep it
  image.at(4, 0) = {std::numeric_limits<float>::infinity(), 0, 0, 1, 1};
  const std::string path = dir.file("out.png");
  const ImageWriteResult written = writeImage(path, image, metadata());
  INFO(written.error);
  REQUIRE(written.ok());
  CHECK(written.nonFiniteValues == 1);

  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  const ReadImage r = readImage(path, OIIO::TypeDesc::UINT8, &config);
  REQUIRE(r.spec.width == 5);
  REQUIRE(r.spec.height == 1);
  REQUIRE(r.spec.nchannels == 4);
  const auto byte = [](float v) { return static_cast<int>(std::lround(v * 255)); };
  const std::array<int, 4> expected[5] = {
      {188, 188, 188, 255},  // srgb(0.5) = 0.7354
      {188, byte(srgb(0.25f)), 0, 128},
      {255, 0, byte(srgb(0.002f)), 255},
      {0, 0, 0, 0},
      {0, 0, 0, 255},
  };
  for (int x = 0; x < 5; ++x)
    for (int c = 0; c < 4; ++c) {
      INFO("pixel " << x << " channel " << c);
      CHECK(static_cast<int>(r.bytes[x * 4 + c]) == expected[x][c]);
    }
}

TEST_CASE("other formats: what OpenImageIO writes for the extension", "[image]") {
  ScratchDirectory dir;
  const Framebuffer image = gradient(2, 6, 1, 4);
  SECTION("TIFF keeps float RGBA") {
    const std::string path = dir.file("out.tif");
    REQUIRE(writeImage(path, image, metadata()).ok());
    const ReadImage r = readImage(path, OIIO::TypeDesc::FLOAT);
    CHECK(r.spec.format == OIIO::TypeDesc::FLOAT);
    REQUIRE(r.spec.nchannels == 4);
    REQUIRE(r.spec.width == 4);
    for (int y = 1; y < 4; ++y)
      for (int x = 2; x < 6; ++x) {
        const float* q = &r.floats[((y - 1) * 4 + (x - 2)) * 4];
        CHECK(q[0] == image.at(x, y).r);
        CHECK(q[3] == image.at(x, y).a);
      }
  }
  SECTION("JPEG has no alpha") {
    const std::string path = dir.file("out.jpg");
    REQUIRE(writeImage(path, image, metadata()).ok());
    CHECK(readImage(path, OIIO::TypeDesc::UINT8).spec.nchannels == 3);
  }
  CHECK(dir.entries().size() == 1);  // no temporary file left over
}

TEST_CASE("a failed write leaves no file and says why", "[image]") {
  ScratchDirectory dir;
  const Framebuffer image = gradient(0, 4, 0, 4);

  SECTION("into a directory that does not exist") {
    const std::string path = dir.file("missing/out.exr");
    const ImageWriteResult r = writeImage(path, image, metadata());
    CHECK_FALSE(r.ok());
    CHECK(r.error.find(path) != std::string::npos);
    CHECK(dir.entries().empty());
  }
  SECTION("over a directory (the temporary file is written, the rename fails)") {
    fs::create_directory(dir.file("taken.exr"));
    const ImageWriteResult r = writeImage(dir.file("taken.exr"), image, metadata());
    CHECK_FALSE(r.ok());
    CHECK(dir.entries() == std::set<std::string>{"taken.exr"});
    CHECK(fs::is_directory(dir.file("taken.exr")));
  }
  SECTION("with an extension no format claims") {
    for (const char* name : {"out.notaformat", "noextension"}) {
      const ImageWriteResult r = writeImage(dir.file(name), image, metadata());
      CHECK_FALSE(r.ok());
      CHECK_FALSE(r.error.empty());
    }
    CHECK(dir.entries().empty());
  }
  SECTION("of an empty image") {
    CHECK_FALSE(writeImage(dir.file("empty.exr"), Framebuffer(0, 0, 0, 0), metadata()).ok());
    CHECK(dir.entries().empty());
  }
  SECTION("an existing image is replaced whole, or kept when the write fails") {
    const std::string path = dir.file("keep.exr");
    REQUIRE(writeImage(path, image, metadata()).ok());
    Framebuffer second = gradient(0, 4, 0, 4);
    second.at(1, 1).r = 42;
    REQUIRE(writeImage(path, second, metadata()).ok());
    CHECK(readImage(path, OIIO::TypeDesc::FLOAT).floats[(1 * 4 + 1) * 5] == 42);
    CHECK(dir.entries() == std::set<std::string>{"keep.exr"});
  }
}

TEST_CASE("worldtoscreen maps the screen window to [-1, 1]", "[image]") {
  Camera camera;
  camera.xResolution = 32;
  camera.yResolution = 16;
  camera.nearClip = 0.5f;
  camera.farClip = 100;
  camera.worldToCamera = Matrix4::translate({0.3f, -0.2f, 4});
  const auto projection = GENERATE(ProjectionType::Perspective, ProjectionType::Orthographic);
  camera.projection = projection;
  camera.fovDegrees = 50;
  camera.screenWindow = Camera::defaultScreenWindow(32, 16, 1);
  camera.update();
  const ImageMetadata m = ImageMetadata::forCamera(camera);
  CHECK(m.fullWidth == 32);
  CHECK(m.fullHeight == 16);
  CHECK(m.worldToCamera == camera.worldToCamera);
  for (const Vec3 world : {Vec3{0, 0, 1}, Vec3{0.7f, -0.4f, 3}, Vec3{-1.5f, 0.9f, 10}}) {
    const Vec3 raster = camera.cameraToRaster(camera.worldToCamera.transformPoint(world));
    const Vec3 screen = m.worldToScreen.transformPoint(world);
    CHECK((screen.x + 1) / 2 * 32 == Approx(raster.x).margin(1e-4));
    CHECK((1 - screen.y) / 2 * 16 == Approx(raster.y).margin(1e-4));
  }
  const Matrix4 toScreen = cameraToScreen(camera);
  CHECK(toScreen.transformPoint({0, 0, 0.5f}).z == Approx(0).margin(1e-6));
  CHECK(toScreen.transformPoint({0, 0, 100}).z == Approx(1));
}

TEST_CASE("compareImages runs idiff with the regression thresholds", "[image]") {
  ScratchDirectory dir;
  const Framebuffer reference = gradient(0, 8, 0, 8);
  REQUIRE(writeImage(dir.file("reference.exr"), reference, metadata()).ok());

  Framebuffer close = reference;
  close.at(3, 3).r += 0.002f;  // under -fail
  REQUIRE(writeImage(dir.file("close.exr"), close, metadata()).ok());
  Framebuffer off = reference;
  off.at(5, 2).g += 0.5f;  // one pixel in 64 is far over 0.02 %
  REQUIRE(writeImage(dir.file("off.exr"), off, metadata()).ok());

  using reyes::test::compareImages;
  const auto same = compareImages(dir.file("reference.exr"), dir.file("reference.exr"));
  INFO(same.output);
  CHECK(same.passed);
  const auto near = compareImages(dir.file("close.exr"), dir.file("reference.exr"));
  INFO(near.output);
  CHECK(near.passed);
  const auto far =
      compareImages(dir.file("off.exr"), dir.file("reference.exr"), {}, dir.file("difference.exr"));
  INFO(far.output);
  CHECK_FALSE(far.passed);
  CHECK(far.status >= 2);
  CHECK(fs::exists(dir.file("difference.exr")));
  const auto missing = compareImages(dir.file("nothing.exr"), dir.file("reference.exr"));
  CHECK_FALSE(missing.passed);
}

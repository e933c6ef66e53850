// Shared helpers for the whole-render tests: rendering RIB text in-process, running the render
// binary, temporary directories and reading images back with OpenImageIO.
#pragma once

#include "tests/temp_dir.h"

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "reyes/renderer.h"
#include "reyes/rib/diagnostics.h"
#include "reyes/scene_builder.h"

namespace rtest {

namespace fs = std::filesystem;

using TempDir = ::tests::TempDir;

inline void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

inline std::string readText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct InProcessRender {
  bool loaded = false;
  int errors = 0;
  std::string messages;
  reyes::RenderStats stats;
  reyes::Framebuffer image{0, 0, 0, 0};
};

// Loads RIB text and renders it in this process. `overrides` as for the command line.
inline InProcessRender renderRib(const std::string& rib,
                                 const reyes::OptionOverrides& overrides = {},
                                 const std::string& sourceName = "test.rib") {
  InProcessRender r;
  reyes::rib::Diagnostics diag;
  reyes::Scene scene;
  r.loaded = reyes::loadSceneFromString(rib, sourceName, scene, diag, overrides);
  if (r.loaded && diag.errorCount() == 0) r.image = reyes::render(scene, r.stats);
  r.errors = diag.errorCount();
  r.messages = diag.str();
  return r;
}

inline InProcessRender renderFile(const std::string& path,
                                  const reyes::OptionOverrides& overrides = {}) {
  InProcessRender r;
  reyes::rib::Diagnostics diag;
  reyes::Scene scene;
  r.loaded = reyes::loadScene(path, scene, diag, overrides);
  if (r.loaded && diag.errorCount() == 0) r.image = reyes::render(scene, r.stats);
  r.errors = diag.errorCount();
  r.messages = diag.str();
  return r;
}

inline std::string quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// `rib` with its Format line replaced, to keep the renders small.
inline std::string withFormat(std::string rib, const std::string& format) {
  const size_t at = rib.find("\nFormat ");
  REQUIRE(at != std::string::npos);
  const size_t end = rib.find('\n', at + 1);
  return rib.replace(at + 1, end - at - 1, format);
}

struct RunResult {
  int status = -1;  // exit status, -1 if killed by a signal
  std::string out, err;
};

// Runs `program` with the (already shell-quoted) argument string; stdout and stderr captured.
inline RunResult run(const std::string& program, const std::string& args, const TempDir& dir) {
  const std::string outPath = dir.file("stdout.txt"), errPath = dir.file("stderr.txt");
  const std::string command = quoted(program) + " " + args + " >" + quoted(outPath) + " 2>" +
                              quoted(errPath) + " </dev/null";
  const int raw = std::system(command.c_str());
  RunResult r;
  r.status = raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = readText(outPath);
  r.err = readText(errPath);
  fs::remove(outPath);
  fs::remove(errPath);
  return r;
}

inline RunResult runRender(const std::string& args, const TempDir& dir) {
  return run(RENDER_PATH, args, dir);
}

// An image read back as float, all channels, with its spec.
struct ImageData {
  bool ok = false;
  std::string error;
  OIIO::ImageSpec spec;
  std::vector<float> pixels;  // data window, spec.nchannels per pixel
};

inline ImageData readImage(const std::string& path) {
  ImageData d;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    d.error = OIIO::geterror();
    return d;
  }
  d.spec = in->spec();
  d.pixels.resize(static_cast<size_t>(d.spec.width) * d.spec.height * d.spec.nchannels);
  d.ok = in->read_image(0, 0, 0, d.spec.nchannels, OIIO::TypeDesc::FLOAT, d.pixels.data());
  if (!d.ok) d.error = in->geterror();
  in->close();
  return d;
}

inline bool allFinite(const reyes::Framebuffer& fb) {
  for (const reyes::Pixel& p : fb.pixels())
    if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b) || !std::isfinite(p.a))
      return false;
  return true;
}

// Bitwise comparison of colour, alpha and depth; returns the number of differing pixels.
inline size_t differingPixels(const reyes::Framebuffer& a, const reyes::Framebuffer& b) {
  if (a.width() != b.width() || a.height() != b.height() || a.x0() != b.x0() || a.y0() != b.y0())
    return static_cast<size_t>(-1);
  size_t n = 0;
  for (size_t i = 0; i < a.pixels().size(); ++i) {
    const reyes::Pixel &p = a.pixels()[i], &q = b.pixels()[i];
    if (std::memcmp(&p, &q, sizeof p) != 0) ++n;
  }
  return n;
}

}  // namespace rtest

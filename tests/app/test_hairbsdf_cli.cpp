// hairbsdf run as a user runs it (interface.md, section 1): its numbers against the library, its
// sampled estimates against its quadrature, its picture, and its errors and exit statuses.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "app/hair_albedo.h"
#include "hair/hair_bsdf.h"
#include "tests/temp_dir.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using shading::Color;

using tests::TempDir;

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Run {
  int status = -1;
  std::string out, err;
};

// Runs the hairbsdf under test with `input` on stdin, without a shell, so that arguments reach
// it exactly as given.
Run hairbsdf(const std::vector<std::string>& args, const std::string& input = "") {
  const TempDir io;
  const std::string in = io.file("stdin"), out = io.file("stdout"), err = io.file("stderr");
  std::ofstream(in, std::ios::binary) << input;

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, in.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> argvStrings{HAIRBSDF_PATH};
  argvStrings.insert(argvStrings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argvStrings)
    argv.push_back(a.data());
  argv.push_back(nullptr);

  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, HAIRBSDF_PATH, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE(spawned == 0);
  int wstatus = 0;
  REQUIRE(waitpid(pid, &wstatus, 0) == pid);
  Run r;
  r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  r.out = readFile(out);
  r.err = readFile(err);
  return r;
}

using Row = std::vector<std::string>;

// CSV with one header line: the header checked, the rows returned.
std::vector<Row> csvRows(const std::string& text, const std::string& expectedHeader) {
  std::istringstream lines(text);
  std::string line;
  REQUIRE(std::getline(lines, line));
  CHECK(line == expectedHeader);
  std::vector<Row> rows;
  while (std::getline(lines, line)) {
    Row row;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');)
      row.push_back(f);
    rows.push_back(std::move(row));
  }
  return rows;
}

double number(const std::string& s) {
  return std::stod(s);
}

// The material of most tests, as a --surface list and as the library sees it.
const std::string kSurface =
    "\"float betaR\" [5] \"color Ctrt\" [0.6 0.4 0.2] \"float Kd\" [0.2] "
    "\"color Cs\" [0.5 0.3 0.1]";
constexpr uint32_t kStrand = 3;
const Color kCs{0.5f, 0.3f, 0.1f};

hair::HairParameters surfaceParameters() {
  hair::HairParameters p;
  p.betaR = 5;
  p.Ctrt = Color(0.6f, 0.4f, 0.2f);
  p.Kd = 0.2f;
  return p;
}

// Degrees to a fibre-frame direction exactly as hairbsdf converts them.
shading::Vec3 direction(double thetaDegrees, double phiDegrees) {
  return hair::fibreDirection(shading::radians(float(thetaDegrees)),
                              shading::radians(float(phiDegrees)));
}

constexpr double kUniformPdf = 1 / (4 * std::numbers::pi);

}  // namespace

// ---- eval --------------------------------------------------------------------------------------

TEST_CASE("eval prints f and pdf exactly as HairBsdf computes them", "[hairbsdf]") {
  struct Query {
    double thetaO, phiO, thetaI, phiI;
  };
  std::vector<Query> queries;
  std::string input;
  for (double thetaO : {-60.0, 0.0, 35.5})
    for (double phiO : {0.0, 120.0})
      for (double thetaI : {-80.0, -30.0, 0.0, 20.25, 75.0})
        for (double phiI : {-170.0, -40.0, 0.0, 90.0, 180.0}) {
          queries.push_back({thetaO, phiO, thetaI, phiI});
          char line[96];
          std::snprintf(line, sizeof line, "%g,%g,%g,%g\n", thetaO, phiO, thetaI, phiI);
          input += line;
        }

  for (const shading::BsdfSampling sampling :
       {shading::BsdfSampling::Importance, shading::BsdfSampling::Uniform}) {
    const bool uniform = sampling == shading::BsdfSampling::Uniform;
    const Run r = hairbsdf({"eval", "--surface", kSurface, "--strand", std::to_string(kStrand),
                            "--sampling", uniform ? "uniform" : "importance"},
                           input);
    REQUIRE(r.status == 0);
    CHECK(r.err.empty());
    const std::vector<Row> rows = csvRows(r.out, "f_r,f_g,f_b,pdf");
    REQUIRE(rows.size() == queries.size());

    const hair::HairBsdf bsdf(surfaceParameters(), sampling);
    for (size_t k = 0; k < rows.size(); ++k) {
      const Query& q = queries[k];
      const hair::HairPoint point = bsdf.prepare(direction(q.thetaO, q.phiO), kCs, kStrand);
      const shading::BsdfValue v = bsdf.eval(point, direction(q.thetaI, q.phiI));
      INFO("line " << k + 1);
      REQUIRE(rows[k].size() == 4);
      CHECK(number(rows[k][0]) == Approx(v.f.r).epsilon(1e-7));
      CHECK(number(rows[k][1]) == Approx(v.f.g).epsilon(1e-7));
      CHECK(number(rows[k][2]) == Approx(v.f.b).epsilon(1e-7));
      CHECK(number(rows[k][3]) == Approx(v.pdf).epsilon(1e-7));
      if (uniform) CHECK(number(rows[k][3]) == Approx(kUniformPdf).epsilon(1e-7));
    }
  }
}

TEST_CASE("eval skips a header line, blank lines and comments", "[hairbsdf]") {
  const Run r =
      hairbsdf({"eval"}, "theta_o,phi_o,theta_i,phi_i\n\n# a comment\n 30 , 0 ,-30, 0\r\n");
  REQUIRE(r.status == 0);
  CHECK(csvRows(r.out, "f_r,f_g,f_b,pdf").size() == 1);
}

TEST_CASE("eval stops at the first malformed line and names it", "[hairbsdf]") {
  struct Case {
    std::string input, message;
    size_t rowsBefore;
  };
  const std::vector<Case> cases{
      {"30,0,-30,0\n30,0,abc,0\n0,0,0,0\n",
       "stdin:2: error: theta_i: expected a number, got 'abc'\n", 1},
      {"30,0,-30\n",
       "stdin:1: error: expected 4 comma-separated values "
       "theta_o,phi_o,theta_i,phi_i, got 3\n",
       0},
      {"30,0,-30,0,7\n",
       "stdin:1: error: expected 4 comma-separated values "
       "theta_o,phi_o,theta_i,phi_i, got 5\n",
       0},
      {"0,0,0,0\n\n95,0,0,0\n", "stdin:3: error: theta_o = 95 is outside [-90, 90] degrees\n", 1},
      {"0,0,0,-180.5\n", "stdin:1: error: phi_i = -180.5 is outside [-180, 180] degrees\n", 0},
      {"0,nan,0,0\n", "stdin:1: error: phi_o: 'nan' is not a finite number\n", 0},
      {"0,0,1e999,0\n", "stdin:1: error: theta_i: '1e999' is not a finite number\n", 0},
      {"0,0,,0\n", "stdin:1: error: theta_i: expected a number, got ''\n", 0},
  };
  for (const Case& c : cases) {
    INFO(c.input);
    const Run r = hairbsdf({"eval"}, c.input);
    CHECK(r.status == 1);
    CHECK(r.err == c.message);
    CHECK(csvRows(r.out, "f_r,f_g,f_b,pdf").size() == c.rowsBefore);
  }
}

// ---- sample ------------------------------------------------------------------------------------

namespace {

struct Sample {
  double thetaI, phiI;
  Color f, weight;
  double pdf;
  std::string lobe;
};

std::vector<Sample> parseSamples(const std::string& csv) {
  std::vector<Sample> samples;
  for (const Row& row :
       csvRows(csv, "theta_i,phi_i,f_r,f_g,f_b,pdf,weight_r,weight_g,weight_b,lobe")) {
    REQUIRE(row.size() == 10);
    const auto color = [&](int k) {
      return Color(float(number(row[k])), float(number(row[k + 1])), float(number(row[k + 2])));
    };
    samples.push_back({number(row[0]), number(row[1]), color(2), color(6), number(row[5]), row[9]});
  }
  return samples;
}

}  // namespace

TEST_CASE("sample prints directions whose weight is f cos(theta_i) / pdf", "[hairbsdf]") {
  const std::vector<std::string> args{"sample",  "--theta-o", "40",     "--phi-o", "20",
                                      "--count", "3000",      "--seed", "7",       "--surface",
                                      kSurface,  "--strand",  "3"};
  const Run r = hairbsdf(args);
  REQUIRE(r.status == 0);
  const std::vector<Sample> samples = parseSamples(r.out);
  REQUIRE(samples.size() == 3000);

  std::string evalInput;
  int lobesSeen[5] = {};
  for (const Sample& s : samples) {
    CHECK(s.thetaI >= -90);
    CHECK(s.thetaI <= 90);
    CHECK(s.phiI >= -180);
    CHECK(s.phiI <= 180);
    REQUIRE(s.pdf > 0);
    const double cosTheta = std::cos(s.thetaI * std::numbers::pi / 180);
    for (int c = 0; c < 3; ++c)
      CHECK(s.weight[c] == Approx(s.f[c] * cosTheta / s.pdf).epsilon(1e-4));
    const std::vector<std::string> names{"R", "TT", "TRT", "G", "D"};
    const auto it = std::find(names.begin(), names.end(), s.lobe);
    REQUIRE(it != names.end());
    ++lobesSeen[it - names.begin()];
    char line[96];
    std::snprintf(line, sizeof line, "40,20,%.9g,%.9g\n", s.thetaI, s.phiI);
    evalInput += line;
  }
  for (int seen : lobesSeen)
    CHECK(seen > 0);  // Kd > 0: all five lobes are drawn

  // The printed directions evaluate to the printed f and pdf.
  const Run e = hairbsdf({"eval", "--surface", kSurface, "--strand", "3"}, evalInput);
  REQUIRE(e.status == 0);
  const std::vector<Row> rows = csvRows(e.out, "f_r,f_g,f_b,pdf");
  REQUIRE(rows.size() == samples.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    INFO("sample " << k);
    CHECK(number(rows[k][0]) == Approx(samples[k].f.r).epsilon(2e-4));
    CHECK(number(rows[k][3]) == Approx(samples[k].pdf).epsilon(2e-4));
  }

  // The same seed gives the same samples; another seed others.
  CHECK(hairbsdf(args).out == r.out);
  std::vector<std::string> reseeded = args;
  reseeded[8] = "8";
  CHECK(hairbsdf(reseeded).out != r.out);
}

TEST_CASE("sample --sampling uniform draws the whole sphere at 1/(4 pi)", "[hairbsdf]") {
  const Run r = hairbsdf({"sample", "--theta-o", "-20", "--count", "500", "--sampling", "uniform"});
  REQUIRE(r.status == 0);
  const std::vector<Sample> samples = parseSamples(r.out);
  REQUIRE(samples.size() == 500);
  int upper = 0;
  for (const Sample& s : samples) {
    CHECK(s.lobe == "U");
    CHECK(s.pdf == Approx(kUniformPdf).epsilon(1e-7));
    upper += s.thetaI > 0;
  }
  CHECK(upper > 200);
  CHECK(upper < 300);
}

// ---- albedo ------------------------------------------------------------------------------------

namespace {

Color albedoOf(const Run& r) {
  REQUIRE(r.status == 0);
  const std::vector<Row> rows = csvRows(r.out, "rho_r,rho_g,rho_b");
  REQUIRE(rows.size() == 1);
  REQUIRE(rows[0].size() == 3);
  return {float(number(rows[0][0])), float(number(rows[0][1])), float(number(rows[0][2]))};
}

}  // namespace

TEST_CASE("albedo agrees with an importance-sampled estimate", "[hairbsdf]") {
  for (const char* thetaO : {"0", "55"}) {
    INFO("theta_o " << thetaO);
    const Color rho = albedoOf(hairbsdf(
        {"albedo", "--theta-o", thetaO, "--phi-o", "10", "--surface", kSurface, "--strand", "3"}));
    const int n = 200000;
    const std::vector<Sample> samples = parseSamples(
        hairbsdf({"sample", "--theta-o", thetaO, "--phi-o", "10", "--count", std::to_string(n),
                  "--seed", "11", "--surface", kSurface, "--strand", "3"})
            .out);
    REQUIRE(samples.size() == size_t(n));
    for (int c = 0; c < 3; ++c) {
      double sum = 0, sum2 = 0;
      for (const Sample& s : samples) {
        sum += s.weight[c];
        sum2 += double(s.weight[c]) * s.weight[c];
      }
      const double mean = sum / n;
      const double standardError = std::sqrt((sum2 / n - mean * mean) / (n - 1));
      INFO("channel " << c << ": quadrature " << rho[c] << ", estimate " << mean << " +- "
                      << standardError);
      CHECK(standardError < 0.005 * rho[c]);  // the comparison below means something
      CHECK(std::abs(mean - rho[c]) < 4 * standardError);
    }
  }
}

TEST_CASE("albedo of the diffuse lobe alone is Kd Cs", "[hairbsdf]") {
  // hair-model.md: Kd Cs / pi^2 has directional albedo exactly Kd Cs.
  const Color rho = albedoOf(hairbsdf({"albedo", "--theta-o", "25", "--surface",
                                       "\"float Ir\" 0 \"float Itt\" 0 \"float Itrt\" 0 \"float "
                                       "Kd\" 0.5 \"color Cs\" [0.2 0.4 0.8]"}));
  CHECK(rho.r == Approx(0.1).epsilon(1e-5));
  CHECK(rho.g == Approx(0.2).epsilon(1e-5));
  CHECK(rho.b == Approx(0.4).epsilon(1e-5));
}

TEST_CASE("the albedo quadrature has converged", "[hairbsdf]") {
  hair::HairParameters narrow;
  narrow.betaR = 2;
  narrow.gammaG = 4;
  for (const hair::HairParameters& params : {hair::HairParameters{}, narrow}) {
    const hair::HairBsdf bsdf(params);
    for (float thetaO : {-80.0f, 30.0f}) {
      const hair::HairPoint point = bsdf.prepare(direction(thetaO, 15), {1, 1, 1}, 5);
      const Color coarse = app::directionalAlbedo(bsdf, point, 1);
      const Color fine = app::directionalAlbedo(bsdf, point, 2);
      INFO("theta_o " << thetaO << ", betaR " << params.betaR);
      CHECK(coarse.r == Approx(fine.r).epsilon(1e-6));
    }
  }
  // What the command prints is this quadrature.
  const hair::HairBsdf bsdf(surfaceParameters());
  const Color direct = app::directionalAlbedo(bsdf, bsdf.prepare(direction(30, 0), kCs, kStrand));
  const Color printed =
      albedoOf(hairbsdf({"albedo", "--theta-o", "30", "--surface", kSurface, "--strand", "3"}));
  for (int c = 0; c < 3; ++c)
    CHECK(printed[c] == Approx(direct[c]).epsilon(1e-7));
}

// ---- plot --------------------------------------------------------------------------------------

namespace {

// Width, height and channels of an image file, and whether its pixels differ at all.
struct ImageFacts {
  int width = 0, height = 0, channels = 0;
  bool hasContent = false;
};

ImageFacts readImage(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  REQUIRE(in);
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<unsigned char> pixels(size_t(spec.width) * spec.height * spec.nchannels);
  REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data()));
  ImageFacts facts{spec.width, spec.height, spec.nchannels, false};
  for (unsigned char p : pixels)
    facts.hasContent |= p != pixels[0];
  CHECK(in->format_name() == std::string("png"));
  return facts;
}

std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    names.push_back(entry.path().filename());
  return names;
}

}  // namespace

TEST_CASE("plot writes a PNG chart of the documented size", "[hairbsdf]") {
  const TempDir dir;
  const std::string png = dir.file("lobes.png");
  const Run r =
      hairbsdf({"plot", "--theta-o", "30", "--phi-o", "-15", "-o", png, "--surface", kSurface});
  REQUIRE(r.status == 0);
  CHECK(r.err.empty());
  CHECK(r.out.empty());
  const ImageFacts image = readImage(png);
  CHECK(image.width == 1600);
  CHECK(image.height == 760);
  CHECK(image.channels == 3);
  CHECK(image.hasContent);
  CHECK(filesIn(dir.path()) == std::vector<std::string>{"lobes.png"});  // no temporary left

  SECTION("replacing an existing file") {
    std::ofstream(png) << "old";
    REQUIRE(hairbsdf({"plot", "--theta-o", "0", "--output", png}).status == 0);
    CHECK(readImage(png).width == 1600);
  }
  SECTION("without the font: a warning and a chart without labels") {
    const Run nofont =
        hairbsdf({"plot", "--theta-o", "0", "-o", png, "--font", dir.file("missing.ttf")});
    CHECK(nofont.status == 0);
    CHECK_THAT(nofont.err, Catch::Contains("warning: font"));
    CHECK(readImage(png).hasContent);
  }
}

TEST_CASE("plot fails cleanly when it cannot write", "[hairbsdf]") {
  const TempDir dir;
  const Run missingDir = hairbsdf({"plot", "--theta-o", "0", "-o", dir.file("no/such/x.png")});
  CHECK(missingDir.status == 1);
  CHECK_THAT(missingDir.err, Catch::Contains("error: cannot write"));
  const Run badFormat = hairbsdf({"plot", "--theta-o", "0", "-o", dir.file("x.nosuchformat")});
  CHECK(badFormat.status == 1);
  CHECK_THAT(badFormat.err, Catch::Contains("error: cannot write"));
  CHECK(filesIn(dir.path()).empty());
}

// ---- errors ------------------------------------------------------------------------------------

TEST_CASE("bad command-line use exits with status 2 and says why", "[hairbsdf]") {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases{
      {{}, "usage: hairbsdf COMMAND"},
      {{"frobnicate"}, "unknown command 'frobnicate'"},
      {{"sample", "--theta-o", "30", "--count", "10", "--bogus"}, "unknown option '--bogus'"},
      {{"sample", "--count", "10", "--theta-o"}, "option --theta-o needs a value"},
      {{"sample", "--theta-o", "abc", "--count", "10"},
       "option --theta-o: expected a number, got 'abc'"},
      {{"sample", "--theta-o", "nan", "--count", "10"}, "'nan' is not a finite number"},
      {{"sample", "--theta-o", "95", "--count", "10"},
       "option --theta-o: theta_o = 95 is outside [-90, 90] degrees"},
      {{"albedo", "--theta-o", "30", "--phi-o", "200"}, "phi_o = 200 is outside [-180, 180]"},
      {{"sample", "--theta-o", "30", "--count", "0"}, "option --count: '0' is out of range"},
      {{"sample", "--theta-o", "30", "--count", "100000000000"}, "is out of range"},
      {{"sample", "--theta-o", "30", "--count", "2.5"}, "expected an integer, got '2.5'"},
      {{"sample", "--theta-o", "30", "--count", "10", "--seed", "-1"}, "option --seed"},
      {{"sample", "--count", "10"}, "missing required option --theta-o"},
      {{"sample", "--theta-o", "30"}, "missing required option --count"},
      {{"sample", "--theta-o", "30", "--count", "5", "--sampling", "stratified"},
       "expected one of importance, uniform, got 'stratified'"},
      {{"albedo", "--theta-o", "30", "extra"}, "unexpected argument 'extra'"},
      {{"plot", "--theta-o", "30"}, "missing required option --output"},
      {{"eval", "--strand", "-3"}, "option --strand"},
      {{"eval", "--count", "3"}, "unknown option '--count'"},
  };
  for (const Case& c : cases) {
    std::string command;
    for (const std::string& a : c.args)
      command += a + " ";
    INFO("hairbsdf " << command);
    const Run r = hairbsdf(c.args);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(c.message));
    CHECK(r.out.empty());
  }
}

TEST_CASE("every command has --help", "[hairbsdf]") {
  for (const char* command : {"eval", "sample", "albedo", "plot"}) {
    const Run r = hairbsdf({command, "--help"});
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::StartsWith(std::string("usage: hairbsdf ") + command));
    CHECK_THAT(r.out, Catch::Contains("--surface"));
  }
  const Run overview = hairbsdf({"--help"});
  CHECK(overview.status == 0);
  CHECK_THAT(overview.out, Catch::Contains("COMMAND"));
}

TEST_CASE("a bad --surface exits with status 1 and FILE:LINE:COL messages", "[hairbsdf]") {
  struct Case {
    std::string surface, message;  // message: a regular expression for one line of stderr
  };
  const std::vector<Case> cases{
      {"\"float betaR\" [5", R"(<surface>:1:\d+: error: .*)"},
      {"\"float betaR\" [nan]", R"(<surface>:1:\d+: error: .*)"},
      {"\"color betaR\" [1 1 1]",
       R"(<surface>:1:1: error: parameter "betaR" of Surface "hair" is a float, not a color)"},
      {"\"float betaR\" [5] \"float fooBar\" [1]",
       R"(<surface>:1:19: error: unknown parameter "fooBar" of Surface "hair")"},
      {"\"string lobeshape\" \"spiky\"", R"(<surface>:1:1: error: lobeshape must be .*)"},
      {"\"float Cs\" [1]", R"(<surface>:1:1: error: Cs must be one colour: .*)"},
      {"\"color Cs\" [1 2]", R"(<surface>:1:\d+: error: .*)"},
  };
  for (const bool eval : {true, false}) {
    for (const Case& c : cases) {
      INFO((eval ? "eval" : "albedo") << " --surface '" << c.surface << "'");
      const Run r = eval ? hairbsdf({"eval", "--surface", c.surface}, "0,0,0,0\n")
                         : hairbsdf({"albedo", "--theta-o", "0", "--surface", c.surface});
      CHECK(r.status == 1);
      CHECK(r.out.empty());
      std::istringstream lines(r.err);
      std::string first;
      std::getline(lines, first);
      CHECK(std::regex_match(first, std::regex(c.message)));
    }
  }
}

TEST_CASE("an out-of-range --surface value is clamped with a warning", "[hairbsdf]") {
  const Run r = hairbsdf({"albedo", "--theta-o", "0", "--surface", "\"float betaR\" [500]"});
  CHECK(r.status == 0);
  CHECK_THAT(r.err, Catch::StartsWith("<surface>:1:1: warning: Surface \"hair\": betaR = 500"));
  CHECK(csvRows(r.out, "rho_r,rho_g,rho_b").size() == 1);
}

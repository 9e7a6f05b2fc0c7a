// report.html in a real browser: Debian's Chromium, headless, lays the page out and the test
// reads back what it drew (each plot's size on the page and the shapes inside it), and parses
// the same bytes as XHTML, where any well-formedness error shows as a parsererror element.
// Skipped where Chromium is not installed (tools/test installs it).
#include "cli_helpers.hpp"

#include "amflat/io/trajectory_file.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

namespace amflat {
namespace {

using namespace amflat::testing;

std::string chromium() {
  if (const char* path = std::getenv("AMFLAT_CHROMIUM")) return path;
  for (const char* path : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (std::filesystem::exists(path)) return path;
  return "";
}

// The DOM after the page loaded and its scripts ran. The page is a local file and must need
// nothing else: every host name resolves to nothing.
std::string rendered_dom(const std::string& browser, const std::string& file) {
  const std::string command = "timeout 120 " + browser +
                              " --headless --no-sandbox --disable-gpu --no-first-run --host-resolver-rules='MAP * ~NOTFOUND'"
                              " --virtual-time-budget=5000 --dump-dom file://" + file + " 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  std::string dom;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) dom += buffer;
  pclose(pipe);
  return dom;
}

// A copy of the page with a script that measures every SVG once the page is laid out.
const char* kMeasure = R"(<script>
//<![CDATA[
window.addEventListener('load', function () {
  var out = {title: document.title, width: document.documentElement.scrollWidth, svgs: []};
  document.querySelectorAll('svg').forEach(function (svg) {
    var box = svg.getBoundingClientRect(), drawn = svg.getBBox();
    out.svgs.push({width: box.width, height: box.height, drawn_width: drawn.width, drawn_height: drawn.height,
                   shapes: svg.querySelectorAll('path,polyline,line,rect,circle,polygon').length,
                   texts: svg.querySelectorAll('text').length});
  });
  var pre = document.createElement('pre');
  pre.id = 'measured';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
//]]>
</script>)";

class ReportInBrowser : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in its own process, in parallel: one folder per process.
    dir_ = temp("report_browser_" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    plan_exit_ = run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + dir_).exit_code;
  }
  void SetUp() override {
    browser_ = chromium();
    if (browser_.empty()) GTEST_SKIP() << "Chromium is not installed (tools/install-deps --test installs it)";
    ASSERT_EQ(plan_exit_, 0);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  static std::string dir_;
  static int plan_exit_;
  std::string browser_;
};

std::string ReportInBrowser::dir_;
int ReportInBrowser::plan_exit_ = -1;

TEST_F(ReportInBrowser, EveryPlotIsLaidOutAndDrawn) {
  std::string page = read_text(dir_ + "/report.html");
  const auto body_end = page.rfind("</body>");
  ASSERT_NE(body_end, std::string::npos);
  page.insert(body_end, kMeasure);
  const std::string measured_page = dir_ + "/measured.html";
  write_text(measured_page, page);
  const std::string dom = rendered_dom(browser_, measured_page);
  const std::string open = "<pre id=\"measured\">", close = "</pre>";
  const auto from = dom.find(open);
  ASSERT_NE(from, std::string::npos) << "the page did not load or its layout script did not run:\n" << dom.substr(0, 500);
  std::string text = dom.substr(from + open.size(), dom.find(close, from) - from - open.size());
  for (std::size_t at; (at = text.find("&quot;")) != std::string::npos;) text.replace(at, 6, "\"");
  const nlohmann::json m = nlohmann::json::parse(text);
  EXPECT_EQ(m["title"], "amflat plan: paper_delivery");
  ASSERT_EQ(m["svgs"].size(), 5u);  // scene views, inputs and attitude, joints, clearance and tracking, robustness
  for (const nlohmann::json& svg : m["svgs"]) {
    // On the page: as wide as the page's column, and scaled, not cropped, to it.
    EXPECT_GT(svg["width"].get<double>(), 500.0) << svg;
    EXPECT_LE(svg["width"].get<double>(), m["width"].get<double>()) << svg;
    EXPECT_GT(svg["height"].get<double>(), 150.0) << svg;
    // Inside: the drawing covers most of the view box and holds curves, axes and labels.
    EXPECT_GT(svg["drawn_width"].get<double>(), 800.0) << svg;
    EXPECT_GT(svg["drawn_height"].get<double>(), 300.0) << svg;
    EXPECT_GT(svg["shapes"].get<int>(), 50) << svg;
    EXPECT_GT(svg["texts"].get<int>(), 20) << svg;
  }
}

TEST_F(ReportInBrowser, TheBrowsersXmlParserAcceptsThePage) {
  const std::string xhtml = dir_ + "/report.xhtml";
  std::filesystem::copy_file(dir_ + "/report.html", xhtml, std::filesystem::copy_options::overwrite_existing);
  const std::string dom = rendered_dom(browser_, xhtml);
  ASSERT_NE(dom.find("<svg"), std::string::npos) << dom.substr(0, 500);
  EXPECT_EQ(dom.find("parsererror"), std::string::npos) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("paper_delivery"), std::string::npos);
}

// An attribute of the 3-D view's canvas in the dumped DOM ("" when absent).
std::string canvas_attribute(const std::string& dom, const std::string& name) {
  const auto canvas = dom.find("<canvas id=\"amflat-3d\"");
  if (canvas == std::string::npos) return "";
  const std::string tag = dom.substr(canvas, dom.find('>', canvas) - canvas);
  const auto at = tag.find(" " + name + "=\"");
  if (at == std::string::npos) return "";
  const auto from = at + name.size() + 3;
  return tag.substr(from, tag.find('"', from) - from);
}

Eigen::Vector3d parse_position(const std::string& text) {
  Eigen::Vector3d p = Eigen::Vector3d::Constant(std::nan(""));
  std::sscanf(text.c_str(), "%lf %lf %lf", &p.x(), &p.y(), &p.z());
  return p;
}

// The sample of trajectory.csv nearest to t.
TrajectorySample sample_at(const std::vector<TrajectorySample>& samples, double t) {
  return *std::min_element(samples.begin(), samples.end(), [&](const TrajectorySample& a, const TrajectorySample& b) {
    return std::abs(a.t - t) < std::abs(b.t - t);
  });
}

// The script runs without error and shows the robot at the time of the URL's #t=: the
// trajectory's base position there; another time, another position.
TEST_F(ReportInBrowser, TheAnimationShowsTheTrajectoryAtTheTimeAskedFor) {
  const std::vector<TrajectorySample> samples = read_trajectory_csv(dir_ + "/trajectory.csv", 2);
  const double duration = samples.back().t;
  Eigen::Vector3d shown[2];
  for (int k = 0; k < 2; ++k) {
    const double asked = (k == 0 ? 0.3 : 0.7) * duration;
    const std::string dom = rendered_dom(browser_, dir_ + "/report.html#t=" + std::to_string(asked));
    ASSERT_NE(dom.find("<canvas id=\"amflat-3d\""), std::string::npos) << dom.substr(0, 500);
    EXPECT_EQ(canvas_attribute(dom, "data-error"), "");
    const std::string t_text = canvas_attribute(dom, "data-t");
    ASSERT_FALSE(t_text.empty()) << "the script did not run";
    const double t = std::strtod(t_text.c_str(), nullptr);
    EXPECT_LE(std::abs(t - asked), 0.01 + 1e-9);  // the nearest frame, 0.02 s apart
    const TrajectorySample s = sample_at(samples, t);
    ASSERT_NEAR(s.t, t, 1e-6);
    shown[k] = parse_position(canvas_attribute(dom, "data-base-position"));
    EXPECT_LT((shown[k] - s.p_WB).norm(), 1e-5) << shown[k].transpose() << " vs " << s.p_WB.transpose();
  }
  EXPECT_GT((shown[1] - shown[0]).norm(), 0.1);
}

// Moving the slider (an input event, as a drag does) moves the robot to that frame.
TEST_F(ReportInBrowser, TheSliderMovesTheRobot) {
  std::string page = read_text(dir_ + "/report.html");
  page.insert(page.rfind("</body>"), R"(<script>
//<![CDATA[
window.addEventListener('load', function () {
  var canvas = document.getElementById('amflat-3d'), slider = document.getElementById('amflat-3d-slider');
  var before = canvas.getAttribute('data-base-position');
  slider.value = slider.max;
  slider.dispatchEvent(new Event('input'));
  var pre = document.createElement('pre');
  pre.id = 'slid';
  pre.textContent = before + '|' + canvas.getAttribute('data-base-position') + '|' + canvas.getAttribute('data-t');
  document.body.appendChild(pre);
});
//]]>
</script>)");
  write_text(dir_ + "/slid.html", page);
  const std::string dom = rendered_dom(browser_, dir_ + "/slid.html");
  EXPECT_EQ(canvas_attribute(dom, "data-error"), "");
  const auto from = dom.find("<pre id=\"slid\">");
  ASSERT_NE(from, std::string::npos) << dom.substr(0, 500);
  const std::string text = dom.substr(from + 15, dom.find("</pre>", from) - from - 15);
  const auto bar = text.find('|'), bar2 = text.rfind('|');
  const std::vector<TrajectorySample> samples = read_trajectory_csv(dir_ + "/trajectory.csv", 2);
  EXPECT_LT((parse_position(text.substr(0, bar)) - samples.front().p_WB).norm(), 1e-5) << text;
  EXPECT_LT((parse_position(text.substr(bar + 1, bar2 - bar - 1)) - samples.back().p_WB).norm(), 1e-5) << text;
  EXPECT_NEAR(std::strtod(text.substr(bar2 + 1).c_str(), nullptr), samples.back().t, 1e-6);
}

// The check can fail: a page cut short is rejected by the same XML parser.
TEST_F(ReportInBrowser, APageCutShortIsRejectedByTheXmlParser) {
  const std::string page = read_text(dir_ + "/report.html");
  const std::string xhtml = dir_ + "/cut.xhtml";
  write_text(xhtml, page.substr(0, page.size() / 2));
  EXPECT_NE(rendered_dom(browser_, xhtml).find("parsererror"), std::string::npos);
}

}  // namespace
}  // namespace amflat

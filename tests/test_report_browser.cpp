// report.html in a real browser: Debian's Chromium, headless, lays the page out and the test
// reads back what it drew (each plot's size on the page and the shapes inside it), and parses
// the same bytes as XHTML, where any well-formedness error shows as a parsererror element.
// Skipped where Chromium is not installed (tools/test installs it).
#include "cli_helpers.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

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
  ASSERT_EQ(m["svgs"].size(), 4u);  // scene views, inputs and attitude, clearance and tracking, robustness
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

// The check can fail: a page cut short is rejected by the same XML parser.
TEST_F(ReportInBrowser, APageCutShortIsRejectedByTheXmlParser) {
  const std::string page = read_text(dir_ + "/report.html");
  const std::string xhtml = dir_ + "/cut.xhtml";
  write_text(xhtml, page.substr(0, page.size() / 2));
  EXPECT_NE(rendered_dom(browser_, xhtml).find("parsererror"), std::string::npos);
}

}  // namespace
}  // namespace amflat

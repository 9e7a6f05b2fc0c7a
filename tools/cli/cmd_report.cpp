#include "commands.hpp"

#include "amflat/io/text_file.hpp"
#include "amflat/report/plan_html.hpp"

#include <cstdio>
#include <iostream>

namespace amflat::cli {

int run_report(const ReportOptions& o) {
  std::string html;
  try {
    html = plan_report_html(o.dir);
  } catch (const std::exception& e) {  // SceneError, CsvError, missing and malformed files alike name the file
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  try {
    write_text_file(o.dir + "/report.html", html);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::printf("wrote %s/report.html\n", o.dir.c_str());
  return kExitOk;
}

}  // namespace amflat::cli

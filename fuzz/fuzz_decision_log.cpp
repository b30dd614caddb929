// libFuzzer target: the decision-log reader (check-log, the arbiter's resume, the run report). A
// line is refused with a DecisionLogError naming FILE:LINE, or read as a record whose written line
// reads back as the same record.
#include <cstdio>
#include <sstream>

#include "decision_log_format.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace beliefguard;
  namespace svc = beliefguard::services;
  std::istringstream in(std::string(fuzz::as_text(data, size)));
  try {
    svc::for_each_decision_log_line(in, "fuzz.jsonl", [](const svc::DecisionLogEntry& e) {
      // The writer leaves out what a line of its kind never carries (a fallback's h), so compare
      // what it writes: its line must read back as the record it wrote.
      const std::string written = svc::to_json_line(e.record);
      const std::string again = svc::to_json_line(svc::parse_decision_log_line(written, "written"));
      if (again != written) {
        std::fprintf(stderr, "fuzz: line %zu written as %s\nthen as %s\n", e.line, written.c_str(),
                     again.c_str());
        fuzz::broken("what the writer writes reads back as the same record");
      }
    });
  } catch (const svc::DecisionLogError& e) {
    fuzz::require_good_message(e.what());
  }
  return 0;
}

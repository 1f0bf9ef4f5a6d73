// `bbq report` (apps/bbq/cmd_report.cc): the page of a small real evaluation
// (scripts/evaluate.sh --quick: real bbq outputs) rendered in a real browser (Debian's headless
// Chromium): a screenshot and the DOM, every expected plot and image there and rendered, no
// error logged by the page; and hostile evaluation folders give notes, never a crash.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../bbq_cli.h"
#include "bbq/io/process.h"

namespace bbq {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::ReadAll;
using testing::RunBbq;

void Write(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

struct Browser {
  int status = -1;
  bool timed_out = false;
  std::string out, err;
};

// Headless Chromium on `html` (as root it needs --no-sandbox), with a fresh profile in
// `scratch`, console messages logged to stderr, a time limit. `mode` is "--dump-dom" or
// "--screenshot=<png>".
Browser RunChromium(const fs::path& html, const std::string& mode, const fs::path& scratch) {
  const fs::path profile = scratch / "profile";
  fs::remove_all(profile);
  fs::create_directories(profile);
  ProcessOptions o;
  o.cwd = scratch.string();
  o.out = Redirect::File((scratch / "chromium.out").string());
  o.err = Redirect::File((scratch / "chromium.err").string());
  Process p({"chromium", "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--enable-logging=stderr", "--v=0", "--user-data-dir=" + profile.string(),
             "--window-size=1400,2000", "--virtual-time-budget=15000", mode,
             "file://" + fs::absolute(html).string()},
            o);
  Browser b;
  b.status = p.WaitFor(120.0, &b.timed_out);
  b.out = ReadAll(scratch / "chromium.out");
  b.err = ReadAll(scratch / "chromium.err");
  fs::remove_all(profile);
  return b;
}

// Chromium's console lines (page messages, uncaught errors) from its stderr.
std::vector<std::string> ConsoleLines(const std::string& err) {
  std::vector<std::string> lines;
  std::istringstream in(err);
  for (std::string l; std::getline(in, l);)
    if (l.find(":CONSOLE") != std::string::npos) lines.push_back(l);
  return lines;
}

// The HTML of <section id="ID" ...>...</section> in the DOM.
std::string SectionOf(const std::string& dom, const std::string& id) {
  const size_t a = dom.find("<section id=\"" + id + "\"");
  if (a == std::string::npos) return "";
  const size_t b = dom.find("</section>", a);
  return dom.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

size_t Count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::string Attr(const std::string& dom, const std::string& name) {
  std::smatch m;
  if (std::regex_search(dom, m, std::regex(name + "=\"([^\"]*)\""))) return m[1];
  return "";
}

// Every inline plot of a section with real content (gnuplot's paths, more than a frame).
size_t PlotsWithContent(const std::string& section) {
  size_t n = 0;
  for (size_t a = section.find("<svg"); a != std::string::npos; a = section.find("<svg", a + 1)) {
    const size_t b = section.find("</svg>", a);
    if (b != std::string::npos && Count(section.substr(a, b - a), "<path") >= 3) ++n;
  }
  return n;
}

// Every embedded PNG of a section with a non-trivial payload.
size_t ImagesWithContent(const std::string& section) {
  size_t n = 0;
  const std::string tag = "src=\"data:image/png;base64,";
  for (size_t a = section.find(tag); a != std::string::npos; a = section.find(tag, a + 1)) {
    const size_t b = section.find('"', a + tag.size());
    if (b != std::string::npos && b - a - tag.size() > 2000) ++n;
  }
  return n;
}

bool IsPng(const fs::path& p, std::uintmax_t min_bytes) {
  const std::string b = ReadAll(p);
  return b.size() >= min_bytes && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

TEST(Report, QuickEvaluationRendersInChromiumWithEveryPlotAndNoError) {
  const fs::path dir = FreshDir("bbq_test_report_eval");
  const fs::path eval = dir / "eval";
  // The evaluation folder from real runs: a 2^4 planner grid, 2 Table I cases, one episode
  // with its video, a 2^4 closed-loop grid, 3 Monte-Carlo cases; then `bbq report eval`.
  ProcessOptions o;
  o.out = Redirect::File((dir / "evaluate.out").string());
  o.err = Redirect::File((dir / "evaluate.err").string());
  Process ev({"bash", std::string(BBQ_SOURCE_DIR) + "/scripts/evaluate.sh", eval.string(),
              "--quick", "--bbq", std::string(BBQ_BIN_DIR) + "/bbq"},
             o);
  bool timed_out = false;
  ASSERT_EQ(ev.WaitFor(600.0, &timed_out), 0) << ReadAll(dir / "evaluate.err");
  ASSERT_FALSE(timed_out);
  const fs::path html = eval / "report.html";
  ASSERT_TRUE(fs::is_regular_file(html));
  const std::string page = ReadAll(html);
  // Self-contained: nothing is fetched (no URL but the SVG namespaces, a policy forbidding any).
  EXPECT_EQ(std::regex_search(page, std::regex("(src|href)=\"(https?:|//|file:)")), false);
  EXPECT_NE(page.find("default-src 'none'"), std::string::npos);

  // The screenshot: a real, non-trivial PNG.
  const fs::path shot = dir / "report.png";
  const Browser s = RunChromium(html, "--screenshot=" + shot.string(), dir);
  ASSERT_FALSE(s.timed_out);
  EXPECT_EQ(s.status, 0) << s.err.substr(0, 2000);
  EXPECT_TRUE(IsPng(shot, 100000)) << fs::exists(shot);
  EXPECT_EQ(ConsoleLines(s.err), std::vector<std::string>{});

  // The DOM after the page's own checks ran (its load handler).
  const Browser d = RunChromium(html, "--dump-dom", dir);
  ASSERT_FALSE(d.timed_out);
  ASSERT_EQ(d.status, 0) << d.err.substr(0, 2000);
  const std::string& dom = d.out;
  EXPECT_EQ(ConsoleLines(d.err), std::vector<std::string>{});
  EXPECT_EQ(Attr(dom, "data-bbq-loaded"), "1") << dom.substr(0, 2000);
  EXPECT_EQ(Attr(dom, "data-bbq-errors"), "0") << SectionOf(dom, "bbq-errors");
  EXPECT_EQ(Count(dom, "<li>"), Count(page, "<li>")) << "the page recorded errors in #bbq-errors";
  size_t figures = 0;
  for (const char* id : {"planner", "table1", "episode", "grid", "mc"}) {
    const std::string sec = SectionOf(dom, id);
    ASSERT_FALSE(sec.empty()) << id;
    EXPECT_NE(sec.find("data-state=\"present\""), std::string::npos)
        << id << ": " << sec.substr(0, 1500);
    EXPECT_EQ(sec.find("plot not made"), std::string::npos) << id;
    figures += Count(sec, "<figure");
  }
  // planner: success by target, by release point, the solve-time histogram.
  EXPECT_EQ(PlotsWithContent(SectionOf(dom, "planner")), 3u);
  // Table I: the landing-error bars.
  EXPECT_EQ(PlotsWithContent(SectionOf(dom, "table1")), 1u);
  // episode: Figs. 6-7 and 3-4 stills from the video at its events (jump, take-off, hit,
  // after it: evaluate.sh --quick plans with the fixed latency, so in any build).
  const size_t images = ImagesWithContent(SectionOf(dom, "episode"));
  EXPECT_GE(images, 5u);
  EXPECT_LE(images, 6u);
  EXPECT_EQ(SectionOf(dom, "episode").find("no still at"), std::string::npos);
  // The closed-loop grid: its 16 episodes; success by target and by release point, and the
  // landing points and the error's distribution if any landed.
  const std::string grid = SectionOf(dom, "grid");
  EXPECT_NE(grid.find("<td>16</td>"), std::string::npos) << grid.substr(0, 3000);
  EXPECT_NE(grid.find("Goal (issue #12): ≥ 99.0 % success"), std::string::npos);
  for (const char* plot : {"grid-by-target", "grid-by-release"})
    EXPECT_NE(grid.find(std::string("data-plot=\"") + plot + "\""), std::string::npos) << plot;
  EXPECT_GE(PlotsWithContent(grid), 2u);
  EXPECT_EQ(PlotsWithContent(grid), Count(grid, "<figure class=\"plot\""));
  const std::string grid_results = ReadAll(eval / "grid/results.csv");
  EXPECT_EQ(Count(grid_results, "\ng"), 16u);  // rows g00..g15
  EXPECT_NE(ReadAll(eval / "cases/grid.yaml").find("start: \"saved\""), std::string::npos);
  // Monte Carlo: the landing points and the error's distribution at least.
  EXPECT_GE(PlotsWithContent(SectionOf(dom, "mc")), 2u);
  // The page checked every figure it holds in the browser (size and content after layout).
  EXPECT_EQ(Attr(dom, "data-bbq-checked"), std::to_string(figures));
  // No scratch folder or temporary left beside the report.
  for (const auto& e : fs::directory_iterator(eval))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
  fs::remove_all(dir);
}

// The browser check can fail: a PNG whose signature is right but whose data is not decodes in
// no browser, and the page records it (data-bbq-errors, #bbq-errors).
TEST(Report, BrowserRecordsAnImageThatDoesNotRender) {
  const fs::path dir = FreshDir("bbq_test_report_broken_image");
  Write(dir / "eval/episode/summary.json", R"({"release_time": 2.5, "success": true})");
  Write(dir / "eval/episode/trajectory.png",
        std::string("\x89PNG\r\n\x1a\n", 8) + std::string(4000, 'x'));
  const auto r = RunBbq({"report", (dir / "eval").string()}, dir / "cli");
  ASSERT_EQ(r.status, 0) << r.err;
  const Browser d = RunChromium(dir / "eval/report.html", "--dump-dom", dir);
  ASSERT_EQ(d.status, 0);
  EXPECT_EQ(Attr(d.out, "data-bbq-loaded"), "1");
  EXPECT_GE(std::atoi(Attr(d.out, "data-bbq-errors").c_str()), 1) << d.out.substr(0, 3000);
  EXPECT_NE(d.out.find("image not rendered: Fig. 6"), std::string::npos);
  fs::remove_all(dir);
}

// Hostile evaluation folders: every bad input is a note in its section (or the section says
// why it could not be made), never a crash; a bad command line or folder is an error.
TEST(Report, HostileInputsGiveNotesNotCrashes) {
  const fs::path dir = FreshDir("bbq_test_report_hostile");
  const fs::path eval = dir / "eval";
  Write(eval / "planner/summary.json", "{\"cases\": 3");  // cut short
  Write(eval / "planner/cases.jsonl", "garbage\n");
  const std::string head =
      "id,line,ball_x,ball_z,ball_vx,ball_vz,target_x,target_z,latency_ms,seed,success,"
      "failure_cause,plan_status,hit,second_contact,landing_x,landing_y,landing_error_m,"
      "takeoff_position_error_m,takeoff_velocity_error_mps,upright_at_end,error,rand_mass_scale,"
      "rand_bad name\n";
  Write(eval / "table1/results.csv",
        head +
            "a,2,0,1.56,0,0,1,0,0,1,1,none,solved,1,0,1.02,0.01,0.0224,0.001,0.01,1,,1.01,3\n"
            "b,3,0,1.56,0,0,1,0,0,1,1,none,solved,1,0,1.02,0.01,nan,0.001,0.01,1,,1.01,3\n"
            "c,4,0,1.56,0,0,1e999,0,0,1,1,none,solved,1,0,1.02,0.01,0.02,0.001,0.01,1,,1.01,3\n"
            "../d,5,0,1.56,0,0,1,0,0,1,0,fell,solved,1,0,,,,,,0,,1.01,3\n"
            "e,6,0,1.56,0,0,1,0,0,1,yes,none,solved,1,0,1.02,0.01,0.02,0.001,0.01,1,,1.01,3\n"
            "f,7,0,1.56,0,0,1,0,0,1,0,\"<script>alert(1)</script>\",solved,1,0,1.3,0.2,0.36,0.001,"
            "0.01,1,\"a, \"\"quoted\"\"\nmessage\",0.95,3\n"
            "g,10,0,1.56,0,0,1,0,0,1,1,fell,solved,1,0,1.02,0.01,0.02,0.001,0.01,1,,1.01,3\n"
            "h,11,,,,,,,,,0,,error,0,,,,,,,0,bad row,,\n");
  Write(eval / "episode/summary.json", R"({"release_time": "soon", "t_jump": 1e308,
        "landing_error_m": -4, "plan": [1, 2], "target": [1]})");
  Write(eval / "episode/video.mp4", "not a video");
  Write(eval / "mc/results.csv", "id,success\n\"unclosed");  // no landing_error_m column
  const auto r = RunBbq({"report", eval.string()}, dir / "cli");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string page = ReadAll(eval / "report.html");
  EXPECT_NE(page.find("id=\"planner\" data-state=\"error\""), std::string::npos);
  EXPECT_NE(page.find("not valid JSON"), std::string::npos);
  // Table I: rows a and f kept; b (nan), c (1e999), ../d (an id that is a path), e (a bad
  // boolean), g (a success that fell) left out, each with its note, h (a case-file row the
  // batch skipped) noted; the bad factor name too.
  EXPECT_NE(page.find("id=\"table1\" data-state=\"present\""), std::string::npos);
  for (const char* note :
       {":3: landing_error_m &#39;nan&#39; is invalid", ":4: target_x &#39;1e999&#39; is invalid",
        ":5: id:", ":6: success &#39;yes&#39; is invalid",
        "&#39;rand_bad name&#39; is not a factor",
        ":9: success 1 with failure_cause &#39;fell&#39;",
        ":10: a case-file row the batch skipped"})
    EXPECT_NE(page.find(note), std::string::npos) << note;
  EXPECT_EQ(page.find("<script>alert"), std::string::npos);  // escaped
  EXPECT_NE(page.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  // The episode: the bad numbers ignored, the missing figures and the unusable video said.
  EXPECT_NE(page.find("id=\"episode\" data-state=\"present\""), std::string::npos);
  EXPECT_NE(page.find("trajectory.png is not there"), std::string::npos);
  EXPECT_NE(page.find("No still could be taken from the video"), std::string::npos);
  EXPECT_NE(page.find("id=\"mc\" data-state=\"error\""), std::string::npos);
  EXPECT_NE(page.find("no column &#39;landing_error_m&#39;"), std::string::npos);
  // No scratch folder left.
  for (const auto& e : fs::directory_iterator(eval))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();

  // A Monte-Carlo folder by hand (the contract's columns, a factor): the factor plot, the
  // costliest factor first, each failure with the command that re-runs it.
  std::string mc = head;
  for (int i = 0; i < 20; ++i) {
    const bool ok = i % 4 != 0;  // failures at low mass scale
    char row[512];
    std::snprintf(row, sizeof row,
                  "m%02d,%d,0,1.56,0,0,1,0,8,%d,%d,%s,solved,1,0,%.3f,0.01,%.3f,0.001,0.01,1,,"
                  "%.3f,%.3f\n",
                  i, i + 2, i, ok ? 1 : 0, ok ? "none" : "second_contact", ok ? 1.02 : 1.3,
                  ok ? 0.0224 : 0.3, ok ? 1.05 : 0.9, 0.1 * (i % 3));
    mc += row;
  }
  // A column name with a space is refused; the factor is the other one.
  Write(dir / "eval2/mc/results.csv", mc);
  Write(dir / "eval2/mc/manifest.json", R"({"cases_file": "c.csv", "config_file": "/x/mc.yaml"})");
  ASSERT_EQ(RunBbq({"report", (dir / "eval2").string()}, dir / "cli").status, 0);
  const std::string mcp = ReadAll(dir / "eval2/report.html");
  EXPECT_NE(mcp.find("id=\"mc\" data-state=\"present\""), std::string::npos);
  EXPECT_NE(mcp.find("data-plot=\"mc-factor-mass_scale\""), std::string::npos);
  EXPECT_NE(mcp.find("data-plot=\"mc-causes\""), std::string::npos);
  const std::string abs_results = (fs::absolute(dir) / "eval2/mc/results.csv").string();
  for (const char* id : {"m00", "m04", "m08", "m12", "m16"})
    EXPECT_NE(
        mcp.find("bbq sim --from-result " + abs_results + " --id " + id + " --config /x/mc.yaml"),
        std::string::npos)
        << id;
  EXPECT_EQ(mcp.find("--id m01 "), std::string::npos);  // a success is not listed
  EXPECT_NE(mcp.find("75.0 %"), std::string::npos);     // 15 of 20

  // A closed-loop grid folder by hand: 80 cases over a grid, the 60 with target x >= 1 fail;
  // the success maps, the goal not met, 50 failures listed with their re-run and the rest
  // counted, no factor plots (the grid section shows none, even for a factor that varies).
  std::string grid = head;
  for (int i = 0; i < 80; ++i) {
    const bool ok = (i / 4) % 4 == 0;
    char row[512];
    std::snprintf(row, sizeof row,
                  "g%02d,%d,%.3f,%.3f,0,0,%.6f,%.3f,8,1,%d,%s,solved,1,0,%.3f,0.01,%.3f,0.001,"
                  "0.01,1,,%.3f,3\n",
                  i, i + 2, 0.5 * (i % 2), 1.5 + 0.5 * ((i / 2) % 2), 0.5 + ((i / 4) % 4) / 3.0,
                  0.125 * (i / 16), ok ? 1 : 0, ok ? "none" : "landing_beyond_radius", 1.0,
                  ok ? 0.05 : 0.2, 0.9 + 0.0025 * i);  // a factor that varies: still no plot
    grid += row;
  }
  Write(dir / "eval2/grid/results.csv", grid);
  ASSERT_EQ(RunBbq({"report", (dir / "eval2").string()}, dir / "cli").status, 0);
  const std::string gp = ReadAll(dir / "eval2/report.html");
  const size_t gs = gp.find("<section id=\"grid\""), ge = gp.find("</section>", gs);
  ASSERT_NE(gs, std::string::npos);
  const std::string gsec = gp.substr(gs, ge - gs);
  EXPECT_NE(gsec.find("data-state=\"present\""), std::string::npos) << gsec.substr(0, 2000);
  for (const char* plot : {"grid-by-target", "grid-by-release", "grid-cdf", "grid-causes"})
    EXPECT_NE(gsec.find(std::string("data-plot=\"") + plot + "\""), std::string::npos) << plot;
  EXPECT_EQ(gsec.find("data-plot=\"grid-factor-"), std::string::npos);
  EXPECT_NE(gsec.find("25.0 %"), std::string::npos);  // 20 of 80
  EXPECT_NE(gsec.find("below the goal: not met"), std::string::npos);
  EXPECT_EQ(Count(gsec, "bbq sim --from-result"), 50u);
  EXPECT_NE(gsec.find("10 further failures not listed"), std::string::npos);

  // An empty folder: every section says it is missing and how to make it.
  fs::create_directories(dir / "empty");
  ASSERT_EQ(RunBbq({"report", (dir / "empty").string()}, dir / "cli").status, 0);
  const std::string empty = ReadAll(dir / "empty/report.html");
  EXPECT_EQ(Count(empty, "data-state=\"missing\""), 5u);
  EXPECT_NE(empty.find("bbq cases grid --same-seed"), std::string::npos);
  EXPECT_NE(empty.find("bbq bench planner --out DIR/planner"), std::string::npos);
  // No such folder: I/O error; an output that is an input: usage error, the input untouched.
  EXPECT_EQ(RunBbq({"report", (dir / "nope").string()}, dir / "cli").status, 3);
  const std::string before = ReadAll(eval / "table1/results.csv");
  const auto same = RunBbq(
      {"report", eval.string(), "--out", (eval / "table1/results.csv").string()}, dir / "cli");
  EXPECT_EQ(same.status, 2) << same.err;
  EXPECT_EQ(ReadAll(eval / "table1/results.csv"), before);
  EXPECT_EQ(RunBbq({"report"}, dir / "cli").status, 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bbq

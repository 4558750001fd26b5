// docs/ARCHITECTURE.md kept true: every file of its core tree, every `file | function` row of the
// table "Where each equation lives", every name of the step loop and every file and name its
// recipes cite exist where it says. And no document or program text names a ticket ("issue N"):
// docs say what, not which ticket.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = RISER_SOURCE_DIR;

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

//! The text between the line starting with `from` and the next line starting with `to` ("" = end).
std::string section(const std::string& doc, const std::string& from, const std::string& to) {
  const auto a = doc.find("\n" + from);
  EXPECT_NE(a, std::string::npos) << "no section " << from;
  if (a == std::string::npos) return "";
  const auto b = to.empty() ? std::string::npos : doc.find("\n" + to, a + 1);
  return doc.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
}

std::vector<std::string> backticked(const std::string& text) {
  std::vector<std::string> out;
  static const std::regex re("`([^`]+)`");
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) out.push_back((*it)[1]);
  return out;
}

bool isWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

//! `word` occurs in `text` as a whole identifier.
bool isWordIn(const std::string& word, const std::string& text) {
  for (auto p = text.find(word); p != std::string::npos; p = text.find(word, p + 1)) {
    const bool before = p == 0 || !isWordChar(text[p - 1]);
    const auto e = p + word.size();
    if (before && (e == text.size() || !isWordChar(text[e]))) return true;
  }
  return false;
}

bool isSourcePath(const std::string& t) {
  return t.find('/') != std::string::npos && t.find(' ') == std::string::npos && t.find('<') == std::string::npos &&
         std::regex_match(t, std::regex(R"([A-Za-z0-9_./-]+\.(hpp|cpp|h|md|json|sh|cmake|py))"));
}

bool isIdentifier(const std::string& t) { return std::regex_match(t, std::regex(R"([A-Za-z_][A-Za-z0-9_]*(::[A-Za-z_][A-Za-z0-9_]*)*(\(\))?)")); }

std::vector<std::string> components(std::string name) {
  if (name.size() > 2 && name.substr(name.size() - 2) == "()") name.resize(name.size() - 2);
  std::vector<std::string> out;
  std::size_t p = 0, q;
  while ((q = name.find("::", p)) != std::string::npos) out.push_back(name.substr(p, q - p)), p = q + 2;
  out.push_back(name.substr(p));
  return out;
}

//! The text of the cited files plus each one's .hpp/.cpp sibling (a declaration and its definition).
std::string textOf(const std::vector<std::string>& files) {
  std::string all;
  for (const auto& f : files) {
    all += readFile(kRoot / f);
    fs::path sib = kRoot / f;
    if (sib.extension() == ".cpp") sib.replace_extension(".hpp");
    else if (sib.extension() == ".hpp") sib.replace_extension(".cpp");
    else continue;
    if (fs::exists(sib)) all += readFile(sib);
  }
  return all;
}

//! Every source file under the given folders, concatenated.
std::string treeText(const std::vector<std::string>& folders) {
  std::string all;
  for (const auto& d : folders)
    for (const auto& e : fs::recursive_directory_iterator(kRoot / d))
      if (e.is_regular_file() && (e.path().extension() == ".hpp" || e.path().extension() == ".cpp"))
        all += readFile(e.path());
  return all;
}

//! Every name exists (all its components as words) in `text`; failures name the context.
void expectNamesIn(const std::vector<std::string>& names, const std::string& text, const std::string& where) {
  for (const auto& n : names)
    for (const auto& c : components(n)) EXPECT_TRUE(isWordIn(c, text)) << where << ": `" << n << "`: no " << c;
}

const std::string kDoc = readFile(kRoot / "docs/ARCHITECTURE.md");

}  // namespace

TEST(ArchitectureDoc, EveryFileOfTheCoreTreeExists) {
  const std::string tree = section(kDoc, "    core/ ", "    ensemble/");
  std::istringstream in(tree);
  std::string line, folder;
  int checked = 0;
  static const std::regex folderRe(R"(^      ([a-z]+)/ )");
  static const std::regex fileRe(R"(([A-Z][A-Za-z0-9]*)\.(\{hpp,cpp\}|hpp|cpp|cmake))");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, folderRe)) folder = m[1];
    for (std::sregex_iterator it(line.begin(), line.end(), fileRe), end; it != end; ++it) {
      const std::string stem = (*it)[1], ext = (*it)[2];
      const fs::path dir = ext == "cmake" ? kRoot / "core" : kRoot / "core" / folder;
      for (const std::string& e : ext == "{hpp,cpp}" ? std::vector<std::string>{"hpp", "cpp"} : std::vector<std::string>{ext}) {
        EXPECT_TRUE(fs::exists(dir / (stem + "." + e))) << "core tree: " << (dir / (stem + "." + e)).string();
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 40);
  // And every folder of core/ is in the tree.
  for (const auto& e : fs::directory_iterator(kRoot / "core"))
    if (e.is_directory()) {
      EXPECT_NE(tree.find("      " + e.path().filename().string() + "/ "), std::string::npos) << e.path();
    }
}

TEST(ArchitectureDoc, EveryRowOfTheEquationTableNamesFilesAndFunctionsThatExist) {
  const std::string table = section(kDoc, "| MODEL.md | equation | file | function |", "## ");
  std::istringstream in(table);
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("| §", 0) != 0) continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '|')) cols.push_back(col);
    ASSERT_GE(cols.size(), 5u) << line;
    const std::vector<std::string> files = backticked(cols[3]), names = backticked(cols[4]);
    ASSERT_FALSE(files.empty()) << line;
    ASSERT_FALSE(names.empty()) << line;
    for (const auto& f : files) EXPECT_TRUE(fs::exists(kRoot / f)) << line << ": no file " << f;
    expectNamesIn(names, textOf(files), line);
    ++rows;
  }
  EXPECT_GE(rows, 25);
}

// The step loop's functions exist in the folder their namespace names (particles::, dsmc::, gas::),
// else somewhere in core/.
TEST(ArchitectureDoc, EveryNameOfTheStepLoopExists) {
  const std::string loop = section(kDoc, "## The step loop", "## ");
  const std::string core = treeText({"core"});
  int checked = 0;
  for (const auto& n : backticked(loop)) {
    if (!isIdentifier(n)) continue;
    const auto c = components(n);
    const std::set<std::string> folders = {"particles", "dsmc", "gas", "physics"};
    const std::string text = c.size() > 1 && folders.count(c[0]) ? treeText({"core/" + c[0]}) : core;
    expectNamesIn({n}, text, "step loop");
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

// A recipe's step cites files and names: each file exists, each name is in one of the step's source
// files (with its header or source beside it), or anywhere in the tree when the step cites none.
TEST(ArchitectureDoc, EveryFileAndNameTheRecipesCiteExistsWhereTheySay) {
  const std::string recipes = section(kDoc, "## Recipes", "");
  const std::string everything = treeText({"core", "ensemble", "analysis", "adaptive", "app", "bench", "tests"});
  std::vector<std::string> steps;
  std::istringstream in(recipes);
  std::string line;
  static const std::regex stepStart(R"(^[0-9]+\. )");
  while (std::getline(in, line)) {
    if (std::regex_search(line, stepStart) || line.rfind("**", 0) == 0 || steps.empty())
      steps.push_back(line + "\n");
    else
      steps.back() += line + "\n";
  }
  int files = 0, names = 0;
  for (const auto& step : steps) {
    const auto tokens = backticked(step);
    std::vector<std::string> sources;
    for (const auto& t : tokens)
      if (isSourcePath(t)) {
        EXPECT_TRUE(fs::exists(kRoot / t)) << "recipe step: " << step << "no file " << t;
        ++files;
        if (t.size() > 4 && (t.substr(t.size() - 4) == ".hpp" || t.substr(t.size() - 4) == ".cpp")) sources.push_back(t);
      }
    const std::string text = sources.empty() ? everything : textOf(sources);
    for (const auto& t : tokens) {
      if (!isIdentifier(t)) continue;
      expectNamesIn({t}, text, "recipe step: " + step);
      ++names;
    }
  }
  EXPECT_GE(files, 40);
  EXPECT_GE(names, 60);
}

// Docs say what, not which ticket: no "issue N" in README.md, docs/*.md or the program's text.
TEST(ArchitectureDoc, NoDocumentOrProgramTextNamesATicket) {
  static const std::regex ticket(R"([Ii]ssue #?[0-9]+)");
  std::vector<fs::path> files = {kRoot / "README.md"};
  for (const auto& e : fs::directory_iterator(kRoot / "docs"))
    if (e.path().extension() == ".md") files.push_back(e.path());
  for (const char* d : {"core", "app", "ensemble", "analysis", "adaptive", "bench", "schema"})
    for (const auto& e : fs::recursive_directory_iterator(kRoot / d))
      if (e.is_regular_file()) files.push_back(e.path());
  for (const auto& f : files) {
    const std::string text = readFile(f);
    std::smatch m;
    if (std::regex_search(text, m, ticket)) ADD_FAILURE() << f.string() << ": names a ticket (\"" << m.str() << "\")";
  }
  EXPECT_GE(files.size(), 100u);
}

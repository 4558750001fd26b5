#pragma once
//! The report as data: a list of blocks (heading, paragraph, table, figure, list) that one renderer
//! turns into markdown and another into HTML, so the two formats cannot say different things.
//! Sections (analysis/ReportSections.hpp, and any a caller adds) only build blocks; they never write.
#include <string>
#include <variant>
#include <vector>

namespace riser::analysis {

struct Heading {
  std::string text;
  int level = 2;  //!< 1: the title (one per report)
};

struct Paragraph {
  enum class Style {
    Plain,    //!< as is in both formats
    Warning,  //!< HTML in the warning colour; markdown as is
    Quote     //!< markdown as a block quote; HTML in the warning colour
  };
  std::string text;
  Style style = Style::Plain;
};

struct TableBlock {
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> bad;  //!< rows drawn in the warning colour (HTML); may be shorter than rows
};

//! One plot: the image when it was made, else why not.
struct Figure {
  std::string file, caption;
  bool made = false;
  std::string error;
};

struct BulletList {
  std::vector<std::string> items;
};

using Block = std::variant<Heading, Paragraph, TableBlock, Figure, BulletList>;

//! Builds one section's blocks.
struct Blocks {
  std::vector<Block> out;
  void heading(const std::string& t) { out.push_back(Heading{t, 2}); }
  void para(const std::string& t, bool warn = false) {
    out.push_back(Paragraph{t, warn ? Paragraph::Style::Warning : Paragraph::Style::Plain});
  }
  void table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
             const std::vector<bool>& bad = {}) {
    out.push_back(TableBlock{head, rows, bad});
  }
};

struct ReportDocument {
  std::string title;  //!< the HTML <title> and the level-1 heading
  std::vector<Block> blocks;
};

//! Markdown (GitHub tables).
std::string toMarkdown(const ReportDocument& doc);
//! A standalone HTML page with the same content.
std::string toHtml(const ReportDocument& doc);
std::string htmlEscape(const std::string& s);
//! Report text as HTML: escaped, and Markdown's inline code (`x`) as <code>x</code>, so that the page
//! shows what report.md renders to, not the backticks. An unpaired backtick stays as it is.
std::string htmlText(const std::string& s);

}  // namespace riser::analysis

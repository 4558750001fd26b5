#include "analysis/ReportDoc.hpp"

#include <sstream>

namespace riser::analysis {

namespace {

template <class... F>
struct Visit : F... {
  using F::operator()...;
};
template <class... F>
Visit(F...) -> Visit<F...>;

}  // namespace

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string htmlText(const std::string& s) {
  const std::string e = htmlEscape(s);
  std::string o;
  std::size_t i = 0;
  while (i < e.size()) {
    const std::size_t a = e.find('`', i);
    const std::size_t b = a == std::string::npos ? a : e.find('`', a + 1);
    if (b == std::string::npos) {
      o += e.substr(i);
      break;
    }
    o += e.substr(i, a - i) + "<code>" + e.substr(a + 1, b - a - 1) + "</code>";
    i = b + 1;
  }
  return o;
}

std::string toMarkdown(const ReportDocument& doc) {
  std::ostringstream md;
  for (const auto& block : doc.blocks)
    std::visit(Visit{[&](const Heading& h) { md << std::string(h.level, '#') << " " << h.text << "\n\n"; },
                     [&](const Paragraph& p) {
                       md << (p.style == Paragraph::Style::Quote ? "> " : "") << p.text << "\n\n";
                     },
                     [&](const TableBlock& t) {
                       md << "|";
                       for (const auto& h : t.head) md << " " << h << " |";
                       md << "\n|";
                       for (std::size_t i = 0; i < t.head.size(); ++i) md << "---|";
                       md << "\n";
                       for (const auto& row : t.rows) {
                         md << "|";
                         for (const auto& c : row) md << " " << c << " |";
                         md << "\n";
                       }
                       md << "\n";
                     },
                     [&](const Figure& f) {
                       if (f.made) md << "![" << f.file << "](" << f.file << ")\n\n" << f.caption << "\n\n";
                       else md << "Plot " << f.file << " not produced: " << f.error << "\n\n";
                     },
                     [&](const BulletList& l) {
                       for (const auto& i : l.items) md << "- " << i << "\n";
                       md << "\n";
                     }},
               block);
  return md.str();
}

std::string toHtml(const ReportDocument& doc) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << htmlEscape(doc.title)
       << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;}code{background:#f2f2f2;padding:0 0.2em;}table{border-collapse:collapse;"
          "margin:1em 0;}td,th{border:1px solid #bbb;padding:3px 7px;font-size:90%;}th{background:#eee;}img{max-width:100%;}"
          ".no{color:#a00;}</style></head><body>\n";
  for (const auto& block : doc.blocks)
    std::visit(Visit{[&](const Heading& h) {
                       html << "<h" << h.level << ">" << htmlText(h.text) << "</h" << h.level << ">\n";
                     },
                     [&](const Paragraph& p) {
                       html << "<p" << (p.style == Paragraph::Style::Plain ? "" : " class=\"no\"") << ">"
                            << htmlText(p.text) << "</p>\n";
                     },
                     [&](const TableBlock& t) {
                       html << "<table><tr>";
                       for (const auto& h : t.head) html << "<th>" << htmlText(h) << "</th>";
                       html << "</tr>\n";
                       for (std::size_t k = 0; k < t.rows.size(); ++k) {
                         html << "<tr" << (k < t.bad.size() && t.bad[k] ? " class=\"no\"" : "") << ">";
                         for (const auto& c : t.rows[k]) html << "<td>" << htmlText(c) << "</td>";
                         html << "</tr>\n";
                       }
                       html << "</table>\n";
                     },
                     [&](const Figure& f) {
                       if (f.made)
                         html << "<figure><img src=\"" << f.file << "\" alt=\"" << f.file << "\"><figcaption>"
                              << htmlText(f.caption) << "</figcaption></figure>\n";
                       else
                         html << "<p class=\"no\">Plot " << f.file << " not produced: " << htmlEscape(f.error) << "</p>\n";
                     },
                     [&](const BulletList& l) {
                       html << "<ul>\n";
                       for (const auto& i : l.items) html << "<li>" << htmlText(i) << "</li>\n";
                       html << "</ul>\n";
                     }},
               block);
  html << "</body></html>\n";
  return html.str();
}

}  // namespace riser::analysis

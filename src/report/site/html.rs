//! HTML text with its escaping: every piece of text or attribute value that comes from a run
//! folder goes through [`esc`], and pages share one shell ([`page`]) with the site's style
//! sheet and its one script (table sorting; the pages read in full without it).

use std::fmt::Write as _;

/// `text` with `&`, `<`, `>`, `"` and `'` escaped: safe as element text and as a quoted
/// attribute value.
///
/// ```
/// use graspbench::report::site::esc;
/// assert_eq!(esc(r#"<a href="x">&'"#), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
/// ```
pub fn esc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// A file name made of `text`: letters, digits, `-`, `_` and `.` kept, anything else `_`
/// (an `exec:` learner's command line becomes a usable page name).
pub fn slug(text: &str) -> String {
    let s: String = text.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    if s.is_empty() || s.starts_with('.') {
        format!("_{s}")
    } else {
        s
    }
}

/// A whole page: `title` (escaped here), the path back to the site's root (`""` or `"../"`),
/// the breadcrumb links above the title, and `body` (HTML, already escaped by its maker).
pub fn page(title: &str, root: &str, crumbs: &[(&str, String)], body: &str) -> String {
    let mut nav = String::new();
    for (text, href) in crumbs {
        let _ = write!(nav, "<a href=\"{}\">{}</a> › ", esc(href), esc(text));
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{t} · graspbench</title>\n<link rel=\"icon\" href=\"data:,\">\n<link rel=\"stylesheet\" href=\"{root}assets/site.css\">\n\
         <script src=\"{root}assets/sort.js\" defer></script>\n</head>\n<body>\n\
         <header><nav aria-label=\"breadcrumb\">{nav}</nav><h1>{t}</h1></header>\n<main>\n{body}</main>\n\
         <footer><p>Made by <code>graspbench site</code> from run folders; every number is read from their files.</p></footer>\n\
         </body>\n</html>\n",
        t = esc(title),
    )
}

/// A table: `caption`, the header cells, and rows of cells (HTML). Columns whose header is in
/// `numeric` sort as numbers; every cell may carry a `data-sort` value through [`num_cell`].
pub fn table(caption: &str, header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = format!(
        "<div class=\"scroll\" tabindex=\"0\" role=\"region\" aria-label=\"{c}\"><table class=\"sortable\">\n<caption>{c}</caption>\n<thead><tr>",
        c = esc(caption)
    );
    for h in header {
        let _ = write!(out, "<th scope=\"col\">{}</th>", esc(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in rows {
        out.push_str("<tr>");
        for cell in row {
            out.push_str(cell);
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table></div>\n");
    out
}

/// A text cell (escaped).
pub fn cell(text: &str) -> String {
    format!("<td>{}</td>", esc(text))
}

/// A cell showing `text` that sorts by `value` (`None`: last).
pub fn num_cell(text: &str, value: Option<f64>) -> String {
    match value.filter(|v| v.is_finite()) {
        Some(v) => format!("<td data-sort=\"{v}\">{}</td>", esc(text)),
        None => format!("<td data-sort=\"\">{}</td>", esc(text)),
    }
}

/// A cell holding a link to `href` reading `text`.
pub fn link_cell(text: &str, href: &str) -> String {
    format!("<td><a href=\"{}\">{}</a></td>", esc(href), esc(text))
}

/// `<p>` of `text` (escaped).
pub fn para(text: &str) -> String {
    format!("<p>{}</p>\n", esc(text))
}

/// The style sheet: readable from 390 px up, tables scroll inside their box, never the page.
pub const CSS: &str = "\
:root{--ink:#1a1a1a;--mute:#555;--line:#ccc;--link:#0b5394}\n\
*{box-sizing:border-box}\n\
body{margin:0 auto;max-width:70rem;padding:0 1rem;font:16px/1.5 system-ui,sans-serif;color:var(--ink);background:#fff}\n\
a{color:var(--link)}\n\
header nav{font-size:.9rem;margin-top:1rem}\n\
h1{font-size:1.6rem;overflow-wrap:anywhere}\n\
h2{font-size:1.25rem;margin-top:2rem}\n\
code{overflow-wrap:anywhere}\n\
dl{display:grid;grid-template-columns:max-content minmax(0,1fr);gap:.2rem 1rem}\n\
dt{font-weight:600}\n\
dd{margin:0;overflow-wrap:anywhere}\n\
.scroll{overflow-x:auto;max-width:100%}\n\
table{border-collapse:collapse;margin:1rem 0;font-size:.9rem}\n\
caption{text-align:left;font-weight:600;padding:.25rem 0}\n\
th,td{border-bottom:1px solid var(--line);padding:.3rem .6rem;text-align:left;vertical-align:top}\n\
th button{font:inherit;font-weight:600;background:none;border:0;padding:0;cursor:pointer;color:var(--link);text-decoration:underline}\n\
img,svg,video{max-width:100%;height:auto}\n\
pre{overflow-x:auto;max-width:100%;font-size:.8rem}\n\
figure{margin:1rem 0}\n\
figcaption{color:var(--mute);font-size:.9rem}\n\
.viewer{width:100%;height:32rem;border:1px solid var(--line)}\n\
.thumbs{list-style:none;padding:0;display:flex;flex-wrap:wrap;gap:.5rem}\n\
.thumbs li{width:5.5rem;text-align:center;font-size:.75rem}\n\
.thumbs a{display:block;overflow-wrap:anywhere}\n\
.thumbs img{display:block;margin:0 auto;border:1px solid var(--line)}\n\
footer{color:var(--mute);font-size:.85rem;border-top:1px solid var(--line);margin-top:3rem}\n";

/// The one script: a button in every header of a `sortable` table sorts its rows by that
/// column (by `data-sort` where the cells have it, else by their text), again to reverse.
pub const SORT_JS: &str = r#""use strict";
document.addEventListener("DOMContentLoaded", function () {
  document.querySelectorAll("table.sortable").forEach(function (table) {
    var heads = table.querySelectorAll("thead th");
    heads.forEach(function (th, col) {
      var button = document.createElement("button");
      button.type = "button";
      button.textContent = th.textContent;
      th.textContent = "";
      th.appendChild(button);
      th.setAttribute("aria-sort", "none");
      button.addEventListener("click", function () {
        var up = th.getAttribute("aria-sort") !== "ascending";
        heads.forEach(function (h) { h.setAttribute("aria-sort", "none"); });
        th.setAttribute("aria-sort", up ? "ascending" : "descending");
        var body = table.tBodies[0];
        var rows = Array.prototype.slice.call(body.rows);
        var key = function (row) {
          var c = row.cells[col];
          if (!c) { return ""; }
          var s = c.getAttribute("data-sort");
          return s === null ? c.textContent.trim() : s;
        };
        rows.sort(function (a, b) {
          var x = key(a), y = key(b);
          if (x === "" || y === "") { return (x === "") - (y === ""); }
          var nx = Number(x), ny = Number(y);
          var d = (!isNaN(nx) && !isNaN(ny)) ? nx - ny : x.localeCompare(y);
          return up ? d : -d;
        });
        rows.forEach(function (r) { body.appendChild(r); });
      });
    });
  });
});
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_from_run_folders_cannot_open_an_element_or_leave_an_attribute() {
        let hostile = "exec:python3 x.py\"><script>alert('x')</script>";
        let cell = cell(hostile);
        assert!(!cell.contains("<script>"), "{cell}");
        assert_eq!(cell, "<td>exec:python3 x.py&quot;&gt;&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;</td>");
        let link = link_cell("a", "x\" onclick=\"y");
        assert_eq!(link, "<td><a href=\"x&quot; onclick=&quot;y\">a</a></td>");
        let page = page("<b>", "", &[], "");
        assert!(page.contains("<title>&lt;b&gt; · graspbench</title>"));
    }

    #[test]
    fn slugs_are_file_names() {
        assert_eq!(slug("ie_id3"), "ie_id3");
        assert_eq!(slug("exec:python3 examples/a.py"), "exec_python3_examples_a.py");
        assert_eq!(slug("../x"), "_.._x");
        assert_eq!(slug(""), "_");
    }

    #[test]
    fn a_cell_without_a_value_sorts_last_and_a_number_sorts_by_value() {
        assert_eq!(num_cell("0.5 [0.4, 0.6]", Some(0.5)), "<td data-sort=\"0.5\">0.5 [0.4, 0.6]</td>");
        assert_eq!(num_cell("—", Some(f64::NAN)), "<td data-sort=\"\">—</td>");
    }
}

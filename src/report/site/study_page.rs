//! A study run's page (`paper sim`, `paper lab` …): its command, its figures (the SVGs its
//! report made, copied beside the page) and its REPORT.md as text.

use super::html::{esc, page};
use super::model::StudyRun;
use super::SiteWriter;
use crate::error::{Error, Result};
use std::fmt::Write as _;

/// Writes `studies/<stem>.html` and copies the run's figures under `studies/<stem>/`.
pub(crate) fn write(w: &mut SiteWriter, s: &StudyRun) -> Result<()> {
    let stem = s.stem();
    let mut body =
        format!("<p>The <code>{}</code> study, made by <code>{}</code>.</p>\n<h2>Figures</h2>\n", esc(&s.study), esc(&s.command.join(" ")));
    for name in &s.figures {
        w.copy(&s.dir.join(name), &format!("studies/{stem}/{name}"))?;
        let what = name.trim_end_matches(".svg").replace('_', " ");
        let _ = writeln!(
            body,
            "<figure><img src=\"{s}/{n}\" alt=\"Figure {a}\"><figcaption>{a}</figcaption></figure>",
            s = esc(&stem),
            n = esc(name),
            a = esc(&what)
        );
    }
    let report = s.dir.join("REPORT.md");
    if report.exists() {
        let text = std::fs::read_to_string(&report).map_err(|e| Error::io(&report, e))?;
        let _ =
            write!(body, "<h2>Report</h2>\n<details open><summary>REPORT.md</summary><pre tabindex=\"0\">{}</pre></details>\n", esc(&text));
    }
    let title = format!("Study run {}", s.dir.display());
    w.page(&format!("studies/{stem}.html"), &page(&title, "../", &[("tasks", "../index.html".into())], &body))
}

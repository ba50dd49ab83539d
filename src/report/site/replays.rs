//! Trial replays in the site: per replay folder (`--replay-dir` of a study), an index with
//! failures first, and per trial a page with Rerun's web viewer opening its `.rrd` (where the
//! viewer was vendored into the site and the page is served over HTTP) above its SVG strip,
//! which is the whole replay where the viewer is absent.

use super::html::{cell, esc, link_cell, page, para, table};
use super::SiteWriter;
use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The viewer's files vendored from the `rerun-notebook` wheel's `static/` folder.
pub const VIEWER_FILES: [&str; 3] = ["widget.js", "widget.css", "re_viewer_bg.wasm"];

/// One recorded trial: its file stem and which of its files exist.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// `<job>-<index>-<outcome>`.
    pub stem: String,
    /// The outcome, the stem's last part (`success`, `slipped` …).
    pub outcome: String,
    /// Its SVG strip.
    pub svg: Option<PathBuf>,
    /// Its Rerun recording.
    pub rrd: Option<PathBuf>,
}

/// The replays in `dir`, failures first, then by name.
pub fn find_replays(dir: &Path) -> Result<Vec<Replay>> {
    let mut stems: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter_map(|n| n.strip_suffix(".svg").or_else(|| n.strip_suffix(".rrd")).map(String::from))
        .collect();
    stems.sort();
    stems.dedup();
    let mut replays: Vec<Replay> = stems
        .into_iter()
        .map(|stem| {
            let file = |ext: &str| Some(dir.join(format!("{stem}.{ext}"))).filter(|p| p.is_file());
            let outcome = stem.rsplit('-').next().unwrap_or("").to_string();
            Replay { svg: file("svg"), rrd: file("rrd"), outcome, stem }
        })
        .collect();
    replays.sort_by(|a, b| (a.outcome == "success").cmp(&(b.outcome == "success")).then(a.stem.cmp(&b.stem)));
    Ok(replays)
}

/// Copies the viewer's files from `from` (the wheel's `rerun_notebook/static/`) into
/// `assets/rerun/`; an error names the file missing.
pub(crate) fn vendor_viewer(w: &mut SiteWriter, from: &Path) -> Result<()> {
    for name in VIEWER_FILES {
        w.copy(&from.join(name), &format!("assets/rerun/{name}"))?;
    }
    w.file("assets/viewer.js", VIEWER_JS.as_bytes())
}

/// Writes `replays/<n>/index.html` and a page per trial of the replay folder `dir`.
pub(crate) fn write(w: &mut SiteWriter, n: usize, dir: &Path, viewer: bool) -> Result<(String, usize)> {
    let replays = find_replays(dir)?;
    let rel = format!("replays/{n}");
    let mut rows = Vec::new();
    for r in &replays {
        write_trial(w, &rel, r, viewer)?;
        rows.push(vec![
            link_cell(&r.stem, &format!("{}.html", super::slug(&r.stem))),
            cell(&r.outcome),
            cell(if r.rrd.is_some() { "yes" } else { "no" }),
        ]);
    }
    let mut body = para(&format!("Trials recorded in {}, failures first.", dir.display()));
    body.push_str(&table("Recorded trials", &["trial", "outcome", "3-D recording"], &rows));
    let title = format!("Replays: {}", dir.display());
    w.page(&format!("{rel}/index.html"), &page(&title, "../../", &[("tasks", "../../index.html".into())], &body))?;
    Ok((format!("{rel}/index.html"), replays.len()))
}

fn write_trial(w: &mut SiteWriter, rel: &str, r: &Replay, viewer: bool) -> Result<()> {
    let stem = super::slug(&r.stem);
    let mut body = format!("<p>Outcome: <strong>{}</strong>.</p>\n", esc(&r.outcome));
    if let Some(rrd) = &r.rrd {
        w.copy(rrd, &format!("{rel}/{stem}.rrd"))?;
        if viewer {
            let _ = write!(
                body,
                "<div class=\"viewer\" id=\"viewer\" data-rrd=\"{s}.rrd\" role=\"region\" aria-label=\"3-D replay\"><p>The 3-D viewer loads here when the site is served over HTTP \
                 (any static host, or <code>python3 -m http.server</code> in the site's folder); from a file it cannot load, and the strip below shows the trial.</p></div>\n\
                 <script src=\"../../assets/viewer.js\" defer></script>\n",
                s = esc(&stem)
            );
        }
        let _ = writeln!(
            body,
            "<p><a href=\"{}.rrd\">The Rerun recording</a> (open it in the Rerun viewer of rerun-sdk 0.36.3).</p>",
            esc(&stem)
        );
    }
    if !viewer || r.rrd.is_none() {
        body.push_str(&para("No 3-D viewer in this site (it is vendored at build time with --viewer): the strip below is the replay."));
    }
    if let Some(svg) = &r.svg {
        w.copy(svg, &format!("{rel}/{stem}.svg"))?;
        let _ = writeln!(
            body,
            "<figure><img src=\"{s}.svg\" alt=\"Six side views of the trial from approach to lift\"><figcaption>Key frames, seen from the side.</figcaption></figure>",
            s = esc(&stem)
        );
    }
    let crumbs = [("tasks", "../../index.html".to_string()), ("replays", "index.html".to_string())];
    w.page(&format!("{rel}/{stem}.html"), &page(&format!("Replay {}", r.stem), "../../", &crumbs, &body))
}

/// Opens the page's recording in the vendored viewer (served over HTTP only: browsers do not
/// load modules and WebAssembly from files), through a minimal stand-in for the notebook
/// widget's model.
const VIEWER_JS: &str = r#""use strict";
(function () {
  var el = document.getElementById("viewer");
  if (!el || location.protocol === "file:") { return; }
  var rrd = new URL(el.getAttribute("data-rrd"), location.href).href;
  var values = { _url: rrd, _width: el.clientWidth || null, _height: el.clientHeight || null, _panel_states: null, _theme: null, _fallback_token: null };
  var model = { get: function (k) { return values[k]; }, on: function () {}, off: function () {}, send: function () {} };
  import(new URL("rerun/widget.js", document.currentScript ? document.currentScript.src : location.href).href).then(function (m) {
    el.textContent = "";
    el.setAttribute("data-state", "loading");
    m.default.render({ model: model, el: el });
    el.setAttribute("data-state", "started");
  });
})();
"#;

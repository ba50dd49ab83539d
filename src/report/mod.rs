//! Results: run folders written atomically, the per-trial CSV, the summary and manifest,
//! the paper's figures and `REPORT.md`.

pub use lab_figures::{lab_figure_stem, paper_figure, write_lab_figures};
pub use lab_markdown::lab_report;
pub use leaderboard::{hit_rate_cell, leaderboard, write_leaderboard, Leaderboard, Row as LeaderboardRow};
pub use perception::{perception_report, perception_table, shape_table, write_perception_csv, write_perception_figure};
pub use records::{
    build_dirty, collect_scatter, epoch_scatter, read_trials_scatter, scatter_from_results, trial_rows, trials_header,
    write_lab_trials_csv, write_trials_csv, write_trials_from_rows, InputSources, Manifest, RunDir,
};
pub use redraw::{redraw, rewrite_report};

pub mod aggregates;
pub mod crosscheck;
pub mod dataset;
/// The paper's figures 12–16 and the plot point type, at their earlier path.
pub mod figures {
    pub use super::plot::model::ScatterPoint;
    pub use super::sim_figures::write_sim_figures;
}
pub mod lab_figures;
pub mod lab_markdown;
pub mod lab_shape_markdown;
mod leaderboard;
mod leaderboard_splits;
pub mod markdown;
pub mod ope;
mod perception;
pub mod physics_check;
pub mod plot;
pub mod power;
pub mod recording;
mod records;
mod redraw;
pub mod replay_svg;
pub mod replays;
pub mod scan_figure;
pub mod sim_figures;
pub mod site;
pub mod text_table;
pub mod trial_log;
pub mod verified;
pub mod wording;

//! Reports for people and programs: comparison tables, JSON documents, figures (PNG via
//! plotters) and the raw data behind them (`.npy`, CSV).

pub mod density_plot;
pub mod iv_b_claims;
pub mod iv_b_report;
pub mod laws_figure;
pub mod mission_report;
pub mod npy;
pub mod oracle_report;
pub mod plan_report;
pub mod plot;
pub mod reproduce;
pub mod sweep_plot;

/// Failure to write a report file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: drawing failed: {msg}")]
    Draw { path: String, msg: String },
}

pub(crate) fn io_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Smallest and largest of `values` ((+∞, −∞) when there are none).
pub(crate) fn min_max(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

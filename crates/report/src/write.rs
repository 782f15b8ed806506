//! [`write_report`]: a study directory's report, its tables, figures and `report.md`.

use std::path::{Path, PathBuf};

use gadrl_study::layout::report_dir;
use gadrl_study::paper::{self, PaperData};

use crate::document::{self, RenderedTables};
use crate::error::{write_file, ReportError, ReportSummary};
use crate::study::Study;
use crate::tables::Tables;
use crate::{
    against_paper, claims, figures, findings, ga_progress, hyperparam_figures, improvement,
    intervals, profiles, setup, summary, table_text,
};

/// Writes the report of the study in `study_dir` into `<study_dir>/report/` (created if
/// missing; files of an earlier report are replaced).
pub fn write_report(study_dir: &Path) -> Result<ReportSummary, ReportError> {
    let study = Study::load(study_dir)?;
    let tables = study.tables();
    let paper = paper::sehgal2022().map_err(|e| ReportError::Parse {
        path: PathBuf::from(paper::PAPER_DATA_PATH),
        message: e.to_string(),
    })?;
    let out = report_dir(study_dir);
    std::fs::create_dir_all(&out).map_err(|source| ReportError::Io {
        path: out.clone(),
        source,
    })?;
    let rendered = render_tables(&study, &tables, &paper);
    let mut table_paths = write_csvs(&out, &rendered)?;
    let specs = figure_specs(&study, &tables);
    let mut figure_paths = Vec::new();
    for spec in &specs {
        figure_paths.extend(spec.chart.save(&out, &spec.stem)?);
    }
    let (hyperparams_md, hyperparams_files) = hyperparam_figures::write_section(&study, &out)?;
    for f in hyperparams_files {
        if f.extension().is_some_and(|e| e == "csv") {
            table_paths.push(f);
        } else {
            figure_paths.push(f);
        }
    }
    let markdown = out.join("report.md");
    write_file(
        &markdown,
        &document::markdown(&study, &rendered, &tables.warnings, &specs, &hyperparams_md),
    )?;
    Ok(ReportSummary {
        markdown,
        tables: table_paths,
        figures: figure_paths,
    })
}

/// Every table as Markdown and CSV text.
fn render_tables(study: &Study, tables: &Tables, paper: &PaperData) -> RenderedTables {
    let claims_text = claims::claims_text(paper, &claims::claims(study, tables, paper));
    RenderedTables {
        measures: tables
            .measures
            .iter()
            .map(|t| (t.measure, table_text::measure_table(t)))
            .collect(),
        aggregate: table_text::aggregate_table(tables),
        improvement: {
            let rows = improvement::improvement_rows(study, tables);
            (!rows.is_empty()).then(|| table_text::improvement_table(&rows))
        },
        hyperparams: table_text::hyperparam_table(tables),
        choice: table_text::choice_table(tables),
        reevaluations: (!tables.reevaluations.is_empty())
            .then(|| table_text::reevaluation_table(tables)),
        cost: table_text::cost_table(tables),
        runs: table_text::runs_table(tables),
        against_paper: against_paper::against_paper_text(&against_paper::against_paper(
            study, tables, paper,
        )),
        findings: findings::findings_markdown(&findings::findings(study, tables)),
        setup: setup::setup_text(&setup::setup(study, paper)),
        setup_sources: setup::setup_sources(paper),
        claims: claims_text.0,
        claims_notes: claims_text.1,
    }
}

/// Writes one CSV per table into `out`, in the report's order; their paths.
fn write_csvs(out: &Path, rendered: &RenderedTables) -> Result<Vec<PathBuf>, ReportError> {
    let mut csvs: Vec<&table_text::TableText> = rendered.measures.iter().map(|(_, t)| t).collect();
    csvs.extend([
        &rendered.aggregate,
        &rendered.hyperparams,
        &rendered.choice,
        &rendered.cost,
        &rendered.runs,
        &rendered.setup,
        &rendered.claims,
    ]);
    csvs.extend(rendered.reevaluations.as_ref());
    csvs.extend(rendered.improvement.as_ref());
    csvs.extend(&rendered.against_paper);
    let mut paths = Vec::new();
    for t in csvs {
        let path = out.join(format!("{}.csv", t.stem));
        write_file(&path, &t.csv)?;
        paths.push(path);
    }
    Ok(paths)
}

/// Every figure of the report, in its order.
fn figure_specs(study: &Study, tables: &Tables) -> Vec<figures::FigureSpec> {
    let mut specs: Vec<figures::FigureSpec> =
        summary::summary_figure(study, tables).into_iter().collect();
    specs.extend(intervals::interval_figure(study, tables));
    specs.extend(intervals::improvement_figure(
        study,
        &improvement::improvement_rows(study, tables),
    ));
    specs.extend(profiles::profile_figures(study, tables));
    specs.extend(figures::success_figures(study));
    specs.extend(figures::return_figures(study));
    specs.extend(figures::tune_figures(study));
    specs.extend(ga_progress::ga_progress_figures(study));
    specs.extend(figures::sweep_figures(study));
    specs
}

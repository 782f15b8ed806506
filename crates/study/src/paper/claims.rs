//! The paper's claims (`[[claims]]` of the data file): each finding its text states, what it
//! compares and where it is, and whether the paper's own Tables 5–8 bear it out.

use std::collections::BTreeSet;

use serde::Deserialize;

use super::{invalid, PaperData, PaperDataError, PaperMethod, PaperTable, PaperTask};

/// What a claim says, and so how it is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClaimKind {
    /// `method` needs less of `table`'s measure than `than`, on each of the tasks.
    Fewer,
    /// `method` needs less than `factor` × `than`'s, on each of the tasks.
    AtMost,
    /// [`ClaimKind::AtMost`] on the majority of the tasks.
    MajorityAtMost,
    /// `method` does not reach the target on any of the tasks.
    NeverReaches,
}

/// One of the paper's findings.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    /// Its key (unique in the file).
    pub id: String,
    /// What it says.
    pub kind: ClaimKind,
    /// The claim in a line.
    pub statement: String,
    /// The paper's words.
    pub quote: String,
    /// Where they are (section, table).
    #[serde(rename = "where")]
    pub location: String,
    /// The row it is about.
    pub method: PaperMethod,
    /// The row it is compared with (not for [`ClaimKind::NeverReaches`]).
    #[serde(default)]
    pub than: Option<PaperMethod>,
    /// The measure compared (not for [`ClaimKind::NeverReaches`], judged on the row's cap).
    #[serde(default)]
    pub table: Option<PaperTable>,
    /// The share of `than`'s value `method`'s must stay under (the sizes' kinds only).
    #[serde(default)]
    pub factor: Option<f64>,
    /// The columns it is about.
    pub tasks: Vec<PaperTask>,
    /// What a reader must know of it, if anything.
    #[serde(default)]
    pub note: Option<String>,
}

impl PaperData {
    /// The paper's value of `method` on `task` in `table` as a claim compares it: epochs as a
    /// count from 1, an inconsistent cell's corrected value where the file gives one, and +∞
    /// where every run sat at the cap (no run reached the target: the cell is a budget).
    pub fn claim_value(&self, table: PaperTable, method: PaperMethod, task: PaperTask) -> f64 {
        if self.runs_at_cap(method, task) >= self.statistic.runs {
            return f64::INFINITY;
        }
        let corrected = self
            .inconsistency_of(table, method, task)
            .and_then(|x| x.corrected);
        match (corrected, table) {
            (Some(v), _) => v,
            (None, PaperTable::Epochs) => self.epoch_count(method, task),
            (None, _) => self.value(table, method, task),
        }
    }

    /// Whether the paper's own tables bear `claim` out on `task` (for
    /// [`ClaimKind::MajorityAtMost`]: the per-task size, [`ClaimKind::AtMost`]'s).
    pub fn claim_holds_in_tables(&self, claim: &Claim, task: PaperTask) -> bool {
        let compared = claim.than.zip(claim.table).map(|(than, table)| {
            (
                self.claim_value(table, claim.method, task),
                self.claim_value(table, than, task),
            )
        });
        match (claim.kind, compared) {
            (ClaimKind::NeverReaches, _) => {
                self.runs_at_cap(claim.method, task) >= self.statistic.runs
            }
            (ClaimKind::Fewer, Some((x, y))) => x < y,
            (ClaimKind::AtMost | ClaimKind::MajorityAtMost, Some((x, y))) => {
                x < claim.factor.unwrap_or(1.0) * y
            }
            _ => false,
        }
    }

    /// Each claim names what its kind compares, and only that; a claim that a row never
    /// reaches the target names only cells where all its runs sat at the cap.
    pub(super) fn validate_claims(&self) -> Result<(), PaperDataError> {
        let mut ids = BTreeSet::new();
        for (i, c) in self.claims.iter().enumerate() {
            let at = format!("claims[{i}] ({})", c.id);
            if c.id.is_empty() || !ids.insert(c.id.as_str()) {
                return invalid(format!("{at}: an id, unique in the file"));
            }
            let tasks: BTreeSet<PaperTask> = c.tasks.iter().copied().collect();
            if c.tasks.is_empty() || tasks.len() != c.tasks.len() {
                return invalid(format!("{at}: one or more tasks, each once"));
            }
            let compares = c.than.is_some() && c.table.is_some() && c.than != Some(c.method);
            let sized = c.factor.is_some_and(|f| f > 0.0 && f <= 1.0);
            let ok = match c.kind {
                ClaimKind::Fewer => compares && c.factor.is_none(),
                ClaimKind::AtMost | ClaimKind::MajorityAtMost => compares && sized,
                ClaimKind::NeverReaches => {
                    c.than.is_none() && c.table.is_none() && c.factor.is_none()
                }
            };
            if !ok {
                return invalid(format!(
                    "{at}: fewer names `than` (another row) and `table`; at_most and \
                     majority_at_most also a `factor` in (0, 1]; never_reaches none of them"
                ));
            }
            if c.kind == ClaimKind::NeverReaches {
                if let Some(t) = c
                    .tasks
                    .iter()
                    .find(|&&t| self.runs_at_cap(c.method, t) < self.statistic.runs)
                {
                    return invalid(format!(
                        "{at}: not every run of {} on {} sits at the cap",
                        c.method.key(),
                        t.key()
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{parse, sehgal2022, PAPER_DATA_TOML};
    use super::*;

    fn paper() -> PaperData {
        sehgal2022().unwrap_or_else(|e| panic!("{e}"))
    }

    fn claim<'a>(p: &'a PaperData, id: &str) -> &'a Claim {
        p.claims.iter().find(|c| c.id == id).unwrap()
    }

    #[test]
    fn the_claims_parse_with_their_quotes() {
        let p = paper();
        assert_eq!(p.claims.len(), 15);
        let headline = claim(&p, "headline_time_saving");
        assert_eq!(headline.kind, ClaimKind::AtMost);
        assert_eq!(headline.tasks, [PaperTask::FetchPush]);
        assert_eq!(headline.factor, Some(0.43));
        assert!(headline.quote.contains("57%"));
        let slide = claim(&p, "slide_exception");
        assert_eq!(
            (slide.method, slide.than),
            (PaperMethod::DdpgHer, Some(PaperMethod::GaDdpgHer))
        );
        assert_eq!(claim(&p, "ppo_never").table, None);
        // Every claim's quote is the paper's text (modulo the "..." that joins two).
        let tex = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/paper/ga-ddpg-her-paper.tex"
        ));
        if let Ok(tex) = tex {
            let plain = tex
                .replace("\\textit{", "")
                .replace("\\%", "%")
                .replace(['{', '}', '$'], "");
            for c in &p.claims {
                for part in c.quote.split(" ... ") {
                    assert!(plain.contains(part), "{}: {part}", c.id);
                }
            }
        } else {
            // The paper's source lies beside the project's checkout, not in it.
            eprintln!("the paper's .tex is not beside the checkout: the quotes were not checked");
        }
    }

    /// The paper's own tables bear its claims out everywhere but where the data file lists a
    /// "text" inconsistency: the majority over half, DDPG+HER against the baselines on
    /// FetchPickAndPlace (where none of them reached the target) and DDPG's door.
    #[test]
    fn the_papers_tables_bear_its_claims_out_but_where_an_inconsistency_says() {
        let p = paper();
        let mut against: Vec<(&str, PaperTask)> = Vec::new();
        for c in &p.claims {
            for &t in &c.tasks {
                if !p.claim_holds_in_tables(c, t) {
                    against.push((c.id.as_str(), t));
                }
            }
        }
        use PaperTask::*;
        assert_eq!(
            against,
            [
                ("majority_over_half", FetchReach),
                ("majority_over_half", FetchSlide),
                ("majority_over_half", AuboReach),
                ("her_beats_ppo", FetchPickAndPlace),
                ("her_beats_a2c", FetchPickAndPlace),
                ("her_beats_ddpg", FetchPickAndPlace),
                ("her_beats_ddpg", DoorOpening),
            ]
        );
        // 3 of 6 is no majority.
        let half = claim(&p, "majority_over_half");
        let holding = half
            .tasks
            .iter()
            .filter(|&&t| p.claim_holds_in_tables(half, t));
        assert_eq!(holding.count(), 3);
        // Counted as the comparison counts them: caps are +∞, epochs from 1.
        assert_eq!(
            p.claim_value(PaperTable::Epochs, PaperMethod::DdpgHer, FetchPickAndPlace),
            f64::INFINITY
        );
        assert_eq!(
            p.claim_value(PaperTable::Epochs, PaperMethod::DdpgHer, DoorOpening),
            48.0
        );
        assert_eq!(
            p.claim_value(PaperTable::Steps, PaperMethod::Ddpg, DoorOpening),
            35_300.0
        );
        // The headline: 565.178 s < 0.43 × 1,314.477 s.
        assert!(p.claim_holds_in_tables(claim(&p, "headline_time_saving"), FetchPush));
    }

    #[test]
    fn bad_claims_give_typed_errors() {
        let bad = |from: &str, to: &str| {
            assert!(PAPER_DATA_TOML.contains(from), "{from}");
            parse(&PAPER_DATA_TOML.replacen(from, to, 1))
        };
        let invalid = |r: Result<PaperData, PaperDataError>| {
            assert!(matches!(r, Err(PaperDataError::Invalid(_))), "{r:?}");
        };
        // A duplicate id; no task; a task twice.
        invalid(bad(
            "id = \"ga_fewer_episodes\"",
            "id = \"ga_fewer_epochs\"",
        ));
        invalid(bad("tasks = [\"FetchSlide\"]", "tasks = []"));
        invalid(bad(
            "tasks = [\"FetchSlide\"]",
            "tasks = [\"FetchSlide\", \"FetchSlide\"]",
        ));
        // A comparison without its other row, against itself, a size without its factor.
        invalid(bad("than = \"ga_ddpg_her\"\n", ""));
        invalid(bad("than = \"ga_ddpg_her\"", "than = \"ddpg_her\""));
        invalid(bad("factor = 0.43\n", ""));
        invalid(bad("factor = 0.43", "factor = 1.5"));
        // PPO reached the target on 9 of its 10 FetchReach runs: not a cap cell.
        invalid(bad(
            "tasks = [\"FetchPickAndPlace\", \"FetchPush\", \"FetchSlide\", \"DoorOpening\", \"AuboReach\"]",
            "tasks = [\"FetchReach\"]",
        ));
        // Unknown kinds and fields, and missing quotes, do not parse.
        let parse_error = |r: Result<PaperData, PaperDataError>| {
            assert!(matches!(r, Err(PaperDataError::Parse(_))), "{r:?}");
        };
        parse_error(bad("kind = \"never_reaches\"", "kind = \"sometimes\""));
        parse_error(bad("id = \"ppo_never\"", "id = \"ppo_never\"\nseen = true"));
        parse_error(bad(
            "quote = \"With the exception of FetchReach, all environments for PPO show a zero success rate.\"\n",
            "",
        ));
    }
}

//! What a job holds, as stored in `scenarios.body`: a scenario, one sea state's question
//! of a sweep (its job joins the question's parts), one part of such a question, an
//! assessment (its job joins its cases' parts) or one part of an assessment.
//!
//! Stored form: the document tagged with its kind, `{"job": "scenario", …the scenario's
//! fields}`, `{"job": "sweep_question", …}`, `{"job": "sweep_part", …}`,
//! `{"job": "assessment", …}`, `{"job": "assessment_part", …}`. The tag sits
//! beside the fields rather than around them, so the history's SQL still reads a
//! scenario's `$.ship` and `$.sea` where it always did.
//!
//! Rows stored before the tag (a plain scenario document, `{"sweep_question": {…}}`,
//! `{"sweep_part": {…}}`) are read as well ([`JobBody::parse`]): a queue upgraded with
//! jobs in it runs them, and a sweep queued before the upgrade still joins.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::assessments::{AssessmentJob, AssessmentPartRef};
use crate::analysis::advice::AdviceSettings;
use crate::scenario::Scenario;
use crate::sweep::{PART_RUNS, PartSpec};

/// A job's stored body.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "job", rename_all = "snake_case")]
pub enum JobBody {
    /// A stand-alone scenario (`POST /api/v1/scenarios`).
    Scenario(Scenario),
    /// One sea state of a sweep: its job joins the question's parts (`sweeps.rs`).
    SweepQuestion(Question),
    /// Some replications of one option of a question.
    SweepPart(PartRef),
    /// An IMO assessment: its job joins the cases' parts (`assessments.rs`).
    Assessment(AssessmentJob),
    /// Some runs of one case of an assessment.
    AssessmentPart(AssessmentPartRef),
}

/// One sea state of a sweep: the base scenario, the options and how to judge them.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Question {
    pub scenario: Scenario,
    pub sea_points: u8,
    pub speeds_kn: Vec<f64>,
    pub headings_deg: Vec<f64>,
    /// A hazard sweep's list at this question: from `initial_heel_deg` at
    /// `heel_rate_deg_per_min` to `final_heel_deg` (absent: no list axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_heel_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heel_rate_deg_per_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_heel_deg: Option<f64>,
    /// A damage sweep's alarm after the breach at this question [s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alarm_after_s: Option<f64>,
    pub advice: AdviceSettings,
    /// Most runs per part, fixed when the sweep is queued so that every join of the
    /// question (in whatever version of the service) replays the same parts.
    #[serde(default = "default_part_runs")]
    pub part_runs: u32,
}

fn default_part_runs() -> u32 {
    PART_RUNS
}

/// Which part of which question a part job runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartRef {
    /// The question's job id (its body holds the scenario and grid).
    pub question: String,
    pub part: PartSpec,
}

/// A stored body that does not read as any kind of job.
#[derive(Debug, thiserror::Error)]
#[error("stored job body: {0}")]
pub struct BodyError(#[from] serde_json::Error);

/// The shapes stored before the tag: the kind was the one key of a wrapper.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
enum Legacy {
    #[serde(rename = "sweep_question")]
    Question(Box<Question>),
    #[serde(rename = "sweep_part")]
    Part(PartRef),
}

impl JobBody {
    /// The text to store.
    pub fn to_stored(&self) -> String {
        // Every field is a plain number, string, list or map: this cannot fail.
        serde_json::to_string(self).expect("a job body serialises")
    }

    /// Read a stored body: tagged, or in a shape stored before the tag (a plain
    /// scenario, `{"sweep_question": …}`, `{"sweep_part": …}`). The kind is decided by
    /// the document's keys, and the error is the one of that kind's fields.
    pub fn parse(text: &str) -> Result<JobBody, BodyError> {
        let value: Value = serde_json::from_str(text)?;
        // A scenario has no `job` field (it denies unknown fields), nor a wrapper's key.
        let wrapper = value
            .as_object()
            .filter(|o| o.len() == 1)
            .is_some_and(|o| o.contains_key("sweep_question") || o.contains_key("sweep_part"));
        Ok(if value.get("job").is_some() {
            serde_json::from_value(value)?
        } else if wrapper {
            match serde_json::from_value(value)? {
                Legacy::Question(q) => JobBody::SweepQuestion(*q),
                Legacy::Part(p) => JobBody::SweepPart(p),
            }
        } else {
            JobBody::Scenario(serde_json::from_value(value)?)
        })
    }

    /// Whether a stored body is an assessment's or one of its parts', read from its tag
    /// alone (the rest of the document, an inline ship perhaps, is skipped, not built).
    pub fn is_assessment(text: &str) -> bool {
        #[derive(Deserialize)]
        struct Tag {
            job: Option<String>,
        }
        serde_json::from_str::<Tag>(text)
            .ok()
            .and_then(|t| t.job)
            .is_some_and(|j| j == "assessment" || j == "assessment_part")
    }

    /// The document `GET /api/v1/scenarios/{id}` serves: a scenario as accepted, a
    /// sweep's job in the wrapper it always had (`{"sweep_question": {…}}`, which the
    /// dashboard reads a sweep's base scenario from).
    pub fn document(&self) -> Value {
        match self {
            JobBody::Scenario(sc) => json!(sc),
            JobBody::SweepQuestion(q) => json!({ "sweep_question": q }),
            JobBody::SweepPart(p) => json!({ "sweep_part": p }),
            JobBody::Assessment(a) => json!({ "assessment": a }),
            JobBody::AssessmentPart(p) => json!({ "assessment_part": p }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario {
        serde_json::from_str(r#"{"name": "s", "population": {"count": 10}}"#).unwrap()
    }

    fn question() -> Question {
        Question {
            scenario: scenario(),
            sea_points: 4,
            speeds_kn: vec![0.0, 10.0],
            headings_deg: vec![90.0],
            initial_heel_deg: None,
            heel_rate_deg_per_min: None,
            final_heel_deg: None,
            alarm_after_s: None,
            advice: AdviceSettings::default(),
            part_runs: 7,
        }
    }

    fn part() -> PartRef {
        PartRef {
            question: "q1".into(),
            part: PartSpec {
                round: 1,
                option: 1,
                from: 20,
                to: 30,
            },
        }
    }

    #[test]
    fn each_kind_reads_back_as_stored() {
        let text = JobBody::Scenario(scenario()).to_stored();
        assert!(text.starts_with(r#"{"job":"scenario","#), "{text}");
        let JobBody::Scenario(sc) = JobBody::parse(&text).unwrap() else {
            panic!("{text}")
        };
        assert_eq!(json!(sc), json!(scenario()));

        let text = JobBody::SweepQuestion(question()).to_stored();
        let JobBody::SweepQuestion(q) = JobBody::parse(&text).unwrap() else {
            panic!("{text}")
        };
        assert_eq!(
            (q.sea_points, q.part_runs, q.speeds_kn),
            (4, 7, vec![0.0, 10.0])
        );

        let text = JobBody::SweepPart(part()).to_stored();
        let JobBody::SweepPart(p) = JobBody::parse(&text).unwrap() else {
            panic!("{text}")
        };
        assert_eq!(p, part());
    }

    #[test]
    fn a_stored_scenario_keeps_its_fields_at_the_top() {
        // The history's SQL reads `$.ship`, `$.sea.points`, `$.speed_kn` of the body.
        let v: Value = serde_json::from_str(&JobBody::Scenario(scenario()).to_stored()).unwrap();
        assert_eq!(v["name"], "s");
        assert_eq!(v["ship"], "builtin:costa-allegra");
        assert!(v.get("population").is_some());
    }

    #[test]
    fn rows_stored_before_the_tag_still_read() {
        let plain = serde_json::to_string(&scenario()).unwrap();
        assert!(matches!(
            JobBody::parse(&plain).unwrap(),
            JobBody::Scenario(sc) if sc.name == "s"
        ));
        let wrapped = json!({ "sweep_question": question() }).to_string();
        assert!(matches!(
            JobBody::parse(&wrapped).unwrap(),
            JobBody::SweepQuestion(q) if q.part_runs == 7
        ));
        let wrapped = json!({ "sweep_part": part() }).to_string();
        assert!(matches!(
            JobBody::parse(&wrapped).unwrap(),
            JobBody::SweepPart(p) if p == part()
        ));
        // A question stored before `part_runs` existed takes the default.
        let mut old = json!({ "sweep_question": question() });
        old["sweep_question"]
            .as_object_mut()
            .unwrap()
            .remove("part_runs");
        let Ok(JobBody::SweepQuestion(q)) = JobBody::parse(&old.to_string()) else {
            panic!("{old}")
        };
        assert_eq!(q.part_runs, PART_RUNS);
    }

    #[test]
    fn the_document_served_keeps_its_old_shapes() {
        assert_eq!(JobBody::Scenario(scenario()).document(), json!(scenario()));
        let doc = JobBody::SweepQuestion(question()).document();
        assert_eq!(doc["sweep_question"]["scenario"]["name"], "s");
        assert_eq!(
            JobBody::SweepPart(part()).document()["sweep_part"]["question"],
            "q1"
        );
    }

    #[test]
    fn an_assessment_is_told_by_its_tag_alone() {
        let a = r#"{"job":"assessment","name":"n","ship":{"decks":[]},"request":{}}"#;
        assert!(JobBody::is_assessment(a));
        assert!(JobBody::is_assessment(r#"{"job":"assessment_part"}"#));
        for other in [
            JobBody::Scenario(scenario()).to_stored(),
            serde_json::to_string(&scenario()).unwrap(),
            JobBody::SweepPart(part()).to_stored(),
            "not json".to_string(),
        ] {
            assert!(!JobBody::is_assessment(&other), "{other}");
        }
    }

    #[test]
    fn a_body_of_no_kind_is_an_error_naming_what_is_wrong() {
        for (text, says) in [
            (r#"{"job": "launch", "x": 1}"#, "launch"),
            (r#"{"job": "sweep_part", "question": "q"}"#, "part"),
            (r#"{"sweep_part": {"question": "q"}}"#, "part"),
            (r#"{"popluation": {"count": 10}}"#, "popluation"),
            ("not json", "expected"),
        ] {
            let e = JobBody::parse(text).unwrap_err().to_string();
            assert!(
                e.starts_with("stored job body: ") && e.contains(says),
                "{text}: {e}"
            );
        }
    }
}

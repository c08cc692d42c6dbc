//! The paper's values beside each code's ([`crate::paper`]): per published flatness the
//! value, its error, and per code the matching group's F with its quoted error and z against
//! the published value.

use super::document::{Block, Cell, Table};
use super::format::{significant, value_pm, z_score};
use super::group::SceneGroup;
use crate::paper::{values_for, PaperValue};
use crate::stats::Species;

/// The table of the scene's published values, or a paragraph saying there are none.
pub fn paper_table(g: &SceneGroup) -> Vec<Block> {
    let values: Vec<&PaperValue> = values_for(&g.scene_name).collect();
    if values.is_empty() {
        return vec![Block::Paragraph(format!(
            "The paper gives no value for scene {}: nothing to compare.",
            g.scene_name
        ))];
    }
    let mut header = vec![
        "source".to_string(),
        "layer".to_string(),
        "region".to_string(),
        "published F".to_string(),
    ];
    for r in &g.results {
        header.push(format!("{} F", r.label));
        header.push(format!("z or difference ({})", r.label));
    }
    let mut table = Table {
        left: (0..header.len()).map(|i| i < 3).collect(),
        header,
        rows: Vec::new(),
    };
    for v in &values {
        let mut row: Vec<Cell> = vec![
            v.source.name().into(),
            species_name(v.species).into(),
            v.region_name().into(),
            value_pm(v.flatness, v.flatness_err).into(),
        ];
        for r in &g.results {
            match v.group(&r.result.summary).filter(|g| g.samples > 0) {
                Some(grp) => {
                    row.push(value_pm(grp.flatness, grp.quoted.flatness_err).into());
                    row.push(z_or_difference(v, grp.flatness, grp.quoted.flatness_err).into());
                }
                None => {
                    row.push("no such cut".into());
                    row.push("—".into());
                }
            }
        }
        table.rows.push(row);
    }
    vec![
        Block::Table(table),
        Block::Paragraph(
            "Published values: the paper's simulation (text after its Figure 5, ±1 % read as one \
             standard error) and the experiment's layer averages over the radial cuts (Figure \
             5's caption, no error quoted; compared with the full cell). z = (code − published) \
             / √(err_code² + err_published²); a z is not a verdict (the paper does not say what \
             its ±1 % is). Against the experiment, which quotes no error, the table gives the \
             difference Δ = code − published and its size relative to the published value: a z \
             over the code's error alone would read hundreds of σ from a difference whose \
             uncertainty (the experiment's) is unknown. The paper gives no <v²> and no simulated lower-layer F: those have no \
             counterpart."
                .to_string(),
        ),
    ]
}

/// The z against `v`, or against a value without an error the difference ("Δ −4.15,
/// −51 %"), never a z; "— (no error)" without bilayer's error.
fn z_or_difference(v: &PaperValue, flatness: f64, err: Option<f64>) -> String {
    if let Some(z) = v.z(flatness, err) {
        return z_score(z);
    }
    match (v.flatness_err, v.difference(flatness)) {
        (None, Some((diff, rel))) => format!(
            "Δ {}, {} % (no z: no error quoted)",
            significant(diff, 3),
            significant(100.0 * rel, 2)
        ),
        _ => "— (no error)".to_string(),
    }
}

fn species_name(s: Species) -> &'static str {
    super::figures::style::species_title(s)
}

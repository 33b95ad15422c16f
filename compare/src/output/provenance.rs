//! What every output says about the code that wrote it
//! (docs/output-formats.md, "Provenance"): the output schema's version
//! and the source revision the binary was built from.
//!
//! - `params.toml` ends with a `[provenance]` table ([`toml_table`]),
//!   which a scenario file may carry and a rerun ignores
//!   ([`crate::harness::ScenarioFile`]);
//! - every CSV's `# ` comment block ends with the same table, so the
//!   comment block of a run's CSV is its `params.toml`
//!   ([`super::CsvOut::save`] puts it there; a checkpoint's copy of a table
//!   does not hold it);
//! - every JSON object the CLI prints has top-level `schema_version` and
//!   `source_revision` keys ([`json_fields`]).
//!
//! Column names follow one rule, also in docs/output-formats.md ("Column
//! names"): a dimensional column ends in `_UNIT`, its unit with `/`
//! written `_` ([`unit_suffix`]); a dimensionless one has no unit suffix.

/// The version of the output schema: the names and meanings of the
/// columns of every CSV, of the keys of `params.toml` and of the JSON
/// objects. Raised on any change of a column's or a key's name or
/// meaning. 1: the first schema with units on every column
/// (docs/output-formats.md, "Renamed columns").
pub const OUTPUT_SCHEMA: u32 = 1;

/// The commit the binary was built from (40 hex digits), or `unknown`
/// outside a git checkout (`compare/build.rs`). The commit only: changes
/// not committed are not recorded.
pub const SOURCE_REVISION: &str = env!("COMPARE_SOURCE_REVISION");

/// The name of the TOML table holding the provenance.
pub const TABLE: &str = "provenance";

/// The `[provenance]` TOML table: `schema_version` and `source_revision`.
pub fn toml_table() -> String {
    format!(
        "[{TABLE}]\nschema_version = {OUTPUT_SCHEMA}\nsource_revision = \"{SOURCE_REVISION}\"\n"
    )
}

/// `toml` (a document of top-level keys) followed by the provenance
/// table: what `params.toml` holds.
pub fn with_table(toml: &str) -> String {
    let mut s = toml.to_string();
    if !s.is_empty() && !s.ends_with('\n') {
        s.push('\n');
    }
    s.push_str(&toml_table());
    s
}

/// Adds the top-level keys `schema_version` and `source_revision` to a
/// JSON object.
pub fn json_fields(object: serde_json::Value) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    m.insert("schema_version".into(), OUTPUT_SCHEMA.into());
    m.insert("source_revision".into(), SOURCE_REVISION.into());
    if let serde_json::Value::Object(rest) = object {
        m.extend(rest);
    }
    serde_json::Value::Object(m)
}

/// The suffix a column in `unit` ends with: `_` and the unit with `/`
/// written `_` (`m/s`: `_m_s`, `J/m`: `_J_m`), nothing for a
/// dimensionless one (`""`).
pub fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!("_{}", unit.replace('/', "_"))
    }
}

/// The provenance of a table read back: `(schema_version,
/// source_revision)` of its comment block's table, if it has one.
pub fn read_table(toml: &str) -> Option<(u32, String)> {
    let t: toml::Table = toml.parse().ok()?;
    let p = t.get(TABLE)?.as_table()?;
    let v = u32::try_from(p.get("schema_version")?.as_integer()?).ok()?;
    let r = p.get("source_revision")?.as_str()?.to_string();
    Some((v, r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_revision_is_a_commit_or_unknown() {
        let r = SOURCE_REVISION;
        assert!(
            r == "unknown" || (r.len() == 40 && r.bytes().all(|b| b.is_ascii_hexdigit())),
            "{r}"
        );
    }

    #[test]
    fn the_table_reads_back_and_follows_the_parameters() {
        let s = with_table("seed = 1");
        assert!(s.starts_with("seed = 1\n[provenance]\n"), "{s}");
        assert_eq!(
            read_table(&s),
            Some((OUTPUT_SCHEMA, SOURCE_REVISION.to_string()))
        );
        assert_eq!(read_table("seed = 1"), None);
    }

    #[test]
    fn suffixes_write_slashes_as_underscores() {
        assert_eq!(unit_suffix("m/s"), "_m_s");
        assert_eq!(unit_suffix("rad/s"), "_rad_s");
        assert_eq!(unit_suffix("mm"), "_mm");
        assert_eq!(unit_suffix(""), "");
    }

    #[test]
    fn json_objects_lead_with_the_provenance() {
        let j = json_fields(serde_json::json!({"scenario": "x"}));
        assert_eq!(j["schema_version"], OUTPUT_SCHEMA);
        assert_eq!(j["source_revision"], SOURCE_REVISION);
        assert_eq!(j["scenario"], "x");
    }
}

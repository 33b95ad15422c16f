//! Scenario files: TOML documents naming a scenario and some of its
//! parameters,
//!
//! ```toml
//! scenario = "binary-collision"
//! eps = 0.9
//! t_c = "1e-6s"     # strings pass through as typed on the command line
//! ```
//!
//! Every key but `scenario` becomes a `key=value` setting, exactly as if
//! given with `--set` (numbers written the shortest way that reads back,
//! booleans as `true`/`false`, strings as they are), so the scenario's own
//! table validates them: an unknown key is refused with the list of known
//! ones. Arrays and tables are refused, but for the `[provenance]` table
//! that ends the `params.toml` a run writes (the schema version and source
//! revision that wrote it, docs/output-formats.md, "Provenance"), which is
//! ignored: a `params.toml` is such a file and reruns its run.

use crate::error::CompareError;
use crate::output::provenance;
use std::path::Path;

/// A scenario file read: the scenario's name and its settings, in file
/// order.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioFile {
    /// The `scenario` key.
    pub scenario: String,
    /// The other keys as `key=value` settings.
    pub settings: Vec<(String, String)>,
}

fn bad(path: &Path, message: String) -> CompareError {
    CompareError::ScenarioFile {
        path: path.to_path_buf(),
        message,
    }
}

impl ScenarioFile {
    /// Parses the text of a scenario file (`path` names it in messages).
    pub fn parse(text: &str, path: &Path) -> Result<Self, CompareError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| bad(path, format!("not valid TOML: {}", e.message())))?;
        let scenario = match table.get("scenario") {
            Some(toml::Value::String(s)) => s.clone(),
            Some(v) => {
                return Err(bad(
                    path,
                    format!("scenario = {v} is not a name; expected scenario = \"name\""),
                ))
            }
            None => {
                return Err(bad(
                    path,
                    "no scenario key; expected scenario = \"name\" (see compare list)".into(),
                ))
            }
        };
        let mut settings = Vec::new();
        for (k, v) in &table {
            if k == "scenario" || (k == provenance::TABLE && v.is_table()) {
                continue;
            }
            let text = match v {
                toml::Value::String(s) => s.clone(),
                toml::Value::Integer(i) => i.to_string(),
                toml::Value::Float(x) => crate::output::num(*x),
                toml::Value::Boolean(b) => b.to_string(),
                other => {
                    return Err(bad(
                        path,
                        format!(
                            "key '{k}' holds a {}; expected a number, a word or true/false",
                            other.type_str()
                        ),
                    ))
                }
            };
            settings.push((k.clone(), text));
        }
        Ok(Self { scenario, settings })
    }

    /// Reads and parses a scenario file.
    pub fn read(path: &Path) -> Result<Self, CompareError> {
        let text = std::fs::read_to_string(path).map_err(|e| CompareError::io(path, e))?;
        Self::parse(&text, path)
    }
}

/// Whether a `compare run` argument names a scenario file rather than a
/// scenario: it ends in `.toml`.
pub fn is_scenario_file(arg: &str) -> bool {
    arg.ends_with(".toml")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_become_settings() {
        let f = ScenarioFile::parse(
            "scenario = \"x\"\neps = 0.9\nn = 3\nt_c = \"1us\"\nclip = true\ntiny = 1e-7\n",
            Path::new("a.toml"),
        )
        .unwrap();
        assert_eq!(f.scenario, "x");
        let s: Vec<(&str, &str)> = f
            .settings
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        assert_eq!(
            s,
            [
                ("clip", "true"),
                ("eps", "0.9"),
                ("n", "3"),
                ("t_c", "1us"),
                ("tiny", "1e-7")
            ]
        );
    }

    #[test]
    fn the_provenance_table_is_ignored() {
        let text = provenance::with_table("scenario = \"x\"\neps = 0.9");
        let f = ScenarioFile::parse(&text, Path::new("params.toml")).unwrap();
        assert_eq!(f.settings, [("eps".to_string(), "0.9".to_string())]);
        // A key of that name that is no table is a setting like any other.
        let f = ScenarioFile::parse("scenario = \"x\"\nprovenance = 1", Path::new("a")).unwrap();
        assert_eq!(f.settings, [("provenance".to_string(), "1".to_string())]);
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let p = Path::new("b.toml");
        let e = ScenarioFile::parse("eps = 0.9", p).unwrap_err();
        assert_eq!(
            e.to_string(),
            "scenario file b.toml: no scenario key; expected scenario = \"name\" (see compare list)"
        );
        assert_eq!(e.exit_code(), 2);
        let e = ScenarioFile::parse("scenario = 3", p).unwrap_err();
        assert!(e.to_string().contains("is not a name"), "{e}");
        let e = ScenarioFile::parse("scenario = \"x\"\n[t]\na = 1", p).unwrap_err();
        assert!(e.to_string().contains("key 't' holds a table"), "{e}");
        let e = ScenarioFile::parse("scenario = ", p).unwrap_err();
        assert!(e.to_string().contains("not valid TOML"), "{e}");
    }
}

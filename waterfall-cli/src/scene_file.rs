//! Scene files: TOML, unknown fields refused, every field validated
//! ([`waterfall_coupling::Scene::validate`]).

use std::path::Path;

use waterfall_coupling::Scene;

/// Loads the scene at `path`, or the embedded default scene (Kegon Falls) for `None`.
///
/// # Errors
/// The file cannot be read, is not TOML of a scene (the message has the line and column), or a
/// field is out of range (the message names the field, the value and the range).
pub fn load(path: Option<&Path>) -> Result<Scene, String> {
    match path {
        None => Ok(Scene::default_scene()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read scene file {}: {e}", p.display()))?;
            Scene::from_toml_str(&text).map_err(|e| format!("scene file {}: {e}", p.display()))
        }
    }
}

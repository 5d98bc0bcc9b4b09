//! `--set KEY=VALUE` (and ROS `-p name:=value`): override one configuration
//! value by its dotted YAML path before the tree is deserialized, so the
//! override is checked by exactly the same schema and rules as the file.

use super::ConfigError;
use serde_yaml::Value;

/// Replace the value at the dotted `key` (`supports.lp_front.damping`) with
/// `raw`, parsed as a YAML scalar. The key must already exist: an override
/// never invents a field.
pub fn apply_override(tree: &mut Value, key: &str, raw: &str) -> Result<(), ConfigError> {
    let fail = |message: String| ConfigError::Override {
        key: key.to_string(),
        message,
    };
    let new_value: Value =
        serde_yaml::from_str(raw).map_err(|e| fail(format!("value `{raw}` is not YAML: {e}")))?;
    if matches!(new_value, Value::Mapping(_) | Value::Sequence(_)) {
        return Err(fail(format!("value `{raw}` must be a single scalar")));
    }
    let mut node = tree;
    let mut walked = String::new();
    for part in key.split('.') {
        let map = node
            .as_mapping_mut()
            .ok_or_else(|| fail(format!("`{walked}` is not a section")))?;
        node = map
            .get_mut(Value::String(part.to_string()))
            .ok_or_else(|| {
                let under = if walked.is_empty() {
                    "the top level"
                } else {
                    &walked
                };
                fail(format!("no key `{part}` under {under}"))
            })?;
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(part);
    }
    if node.is_mapping() {
        return Err(fail("names a section, not a value".to_string()));
    }
    *node = new_value;
    Ok(())
}

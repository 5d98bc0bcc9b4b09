//! `--ros-args … [--]` on the command line, parsed as rcl does it (ros2-client
//! does not): parameter files and overrides, remapping of the node's name,
//! namespace and topics, log settings.
//!
//! Supported: `-p/--param [node:]name:=value`, `--params-file FILE`,
//! `-r/--remap [node:]from:=to` (incl. `__ns`, `__node`/`__name`, and topic
//! names, relative, absolute or `~/private`), `--log-level [logger:=]level`,
//! `--enable-/--disable-rosout-logs`, `--enable-/--disable-stdout-logs`,
//! `--enable-/--disable-external-lib-logs`, `--log-config-file FILE` and
//! `-e/--enclave NAME` (both accepted and ignored). ROS arguments run from
//! `--ros-args` to `--` or the end, and there may be several such sections;
//! everything else is the program's own arguments. Anything unknown inside
//! a section is an error, as in rclcpp.

use std::path::PathBuf;

/// A command line that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RosArgsError {
    /// A flag without its value.
    #[error("--ros-args: `{flag}` needs a value")]
    MissingValue {
        /// The flag.
        flag: String,
    },
    /// A `-p` or `-r` item without `:=`.
    #[error("--ros-args: `{flag} {item}`: expected {expected}")]
    BadItem {
        /// The flag.
        flag: String,
        /// The item.
        item: String,
        /// The expected form.
        expected: &'static str,
    },
    /// An unknown log level.
    #[error("--ros-args: --log-level `{0}`: expected debug, info, warn, error or fatal")]
    LogLevel(String),
    /// An unknown ROS argument.
    #[error("--ros-args: unknown argument `{0}`")]
    Unknown(String),
    /// A node name or namespace that ROS does not allow.
    #[error("--ros-args: invalid {what} `{value}`: {reason}")]
    BadName {
        /// Node name or namespace.
        what: &'static str,
        /// The value.
        value: String,
        /// Why.
        reason: String,
    },
}

/// One parameter source, in command-line order (later ones win).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParamItem {
    /// `--params-file FILE`.
    File(PathBuf),
    /// `-p [node:]name:=value` (value is YAML text).
    Override {
        /// Node the override is for (`None`: every node).
        node: Option<String>,
        /// Parameter name.
        name: String,
        /// YAML text of the value.
        value: String,
    },
}

/// One `-r` rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// Node the rule is for (`None`: every node).
    pub node: Option<String>,
    /// Name matched.
    pub from: String,
    /// Replacement.
    pub to: String,
}

/// Log severities, as rcl names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// debug
    Debug,
    /// info
    Info,
    /// warn
    Warn,
    /// error
    Error,
    /// fatal
    Fatal,
}

impl Severity {
    fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_lowercase().as_str() {
            "debug" => Severity::Debug,
            "info" => Severity::Info,
            "warn" | "warning" => Severity::Warn,
            "error" => Severity::Error,
            "fatal" => Severity::Fatal,
            _ => return None,
        })
    }
}

/// Everything found in the `--ros-args` sections.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosArgs {
    /// Parameter files and overrides, in order.
    pub params: Vec<ParamItem>,
    /// Remapping rules, in order (the first match wins, as in rcl).
    pub remaps: Vec<Remap>,
    /// `--log-level`: (logger or `None` for the default, level).
    pub log_levels: Vec<(Option<String>, Severity)>,
    /// Publish log lines on /rosout.
    pub rosout_logs: bool,
    /// Print log lines on the console.
    pub stdout_logs: bool,
    /// Items accepted but without effect here (enclave, log config file,
    /// external library logs), for a warning.
    pub ignored: Vec<String>,
}

impl Default for RosArgs {
    fn default() -> Self {
        Self {
            params: Vec::new(),
            remaps: Vec::new(),
            log_levels: Vec::new(),
            rosout_logs: true,
            stdout_logs: true,
            ignored: Vec::new(),
        }
    }
}

/// Split `argv` (without the program name) into the program's own
/// arguments and the ROS arguments (the contents of the `--ros-args`
/// sections, without the markers).
pub fn split(args: &[String]) -> (Vec<String>, Vec<String>) {
    let (mut user, mut ros) = (Vec::new(), Vec::new());
    let mut in_ros = false;
    for a in args {
        match a.as_str() {
            "--ros-args" => in_ros = true,
            "--" if in_ros => in_ros = false,
            _ if in_ros => ros.push(a.clone()),
            _ => user.push(a.clone()),
        }
    }
    (user, ros)
}

/// `[node:]lhs:=rhs` → (node, lhs, rhs).
fn split_assignment(item: &str) -> Option<(Option<String>, String, String)> {
    let (lhs, rhs) = item.split_once(":=")?;
    let (node, name) = match lhs.split_once(':') {
        Some((n, rest)) => (Some(n.to_string()), rest),
        None => (None, lhs),
    };
    if name.is_empty() {
        return None;
    }
    Some((node, name.to_string(), rhs.to_string()))
}

impl RosArgs {
    /// Parse the ROS arguments (as returned by [`split`]).
    pub fn parse(ros: &[String]) -> Result<Self, RosArgsError> {
        let mut out = RosArgs::default();
        let mut it = ros.iter();
        while let Some(flag) = it.next() {
            let mut value = |flag: &str| {
                it.next()
                    .cloned()
                    .ok_or_else(|| RosArgsError::MissingValue {
                        flag: flag.to_string(),
                    })
            };
            match flag.as_str() {
                "-p" | "--param" => {
                    let item = value(flag)?;
                    let (node, name, value) =
                        split_assignment(&item).ok_or_else(|| RosArgsError::BadItem {
                            flag: flag.clone(),
                            item: item.clone(),
                            expected: "[node:]name:=value",
                        })?;
                    out.params.push(ParamItem::Override { node, name, value });
                }
                "--params-file" => out.params.push(ParamItem::File(value(flag)?.into())),
                "-r" | "--remap" => {
                    let item = value(flag)?;
                    let (node, from, to) = split_assignment(&item)
                        .filter(|(_, _, to)| !to.is_empty())
                        .ok_or_else(|| RosArgsError::BadItem {
                            flag: flag.clone(),
                            item: item.clone(),
                            expected: "[node:]from:=to",
                        })?;
                    out.remaps.push(Remap { node, from, to });
                }
                "--log-level" => {
                    let item = value(flag)?;
                    let (logger, level) = match item.split_once(":=") {
                        Some((l, v)) => (Some(l.to_string()), v.to_string()),
                        None => (None, item.clone()),
                    };
                    let sev = Severity::parse(&level).ok_or(RosArgsError::LogLevel(level))?;
                    out.log_levels.push((logger, sev));
                }
                "--enable-rosout-logs" => out.rosout_logs = true,
                "--disable-rosout-logs" => out.rosout_logs = false,
                "--enable-stdout-logs" => out.stdout_logs = true,
                "--disable-stdout-logs" => out.stdout_logs = false,
                "--enable-external-lib-logs" | "--disable-external-lib-logs" => {
                    out.ignored.push(flag.clone())
                }
                "--log-config-file" | "-e" | "--enclave" => {
                    let v = value(flag)?;
                    out.ignored.push(format!("{flag} {v}"));
                }
                other => return Err(RosArgsError::Unknown(other.to_string())),
            }
        }
        Ok(out)
    }

    fn rules_for<'a>(&'a self, node: &'a str) -> impl Iterator<Item = &'a Remap> + 'a {
        self.remaps
            .iter()
            .filter(move |r| r.node.as_deref().is_none_or(|n| n == node))
    }

    /// The node's name and namespace after `__node`/`__name` and `__ns`
    /// remapping (the first matching rule of each kind wins).
    pub fn node_identity(
        &self,
        name: &str,
        namespace: &str,
    ) -> Result<(String, String), RosArgsError> {
        let mut new_name = name.to_string();
        let mut new_ns = namespace.to_string();
        if let Some(r) = self
            .rules_for(name)
            .find(|r| r.from == "__node" || r.from == "__name")
        {
            new_name = r.to.clone();
        }
        if let Some(r) = self.rules_for(name).find(|r| r.from == "__ns") {
            new_ns = r.to.clone();
        }
        let new_ns = absolute_namespace(new_ns);
        ros2_client::NodeName::new(&new_ns, &new_name).map_err(|e| RosArgsError::BadName {
            what: "node name or namespace",
            value: format!("{new_ns} {new_name}"),
            reason: e.to_string(),
        })?;
        Ok((new_name, new_ns))
    }

    /// The fully qualified name of topic `topic` for node `node` in
    /// namespace `ns`, after topic remapping.
    pub fn resolve_topic(&self, node: &str, ns: &str, topic: &str) -> String {
        let full = expand(node, ns, topic);
        for r in self.rules_for(node) {
            if r.from.starts_with("__") {
                continue;
            }
            if expand(node, ns, &r.from) == full {
                return expand(node, ns, &r.to);
            }
        }
        full
    }

    /// The program's default log severity (`--log-level LEVEL` or
    /// `--log-level <node>:=LEVEL`; the last one wins).
    pub fn severity_for(&self, node: &str) -> Severity {
        self.log_levels
            .iter()
            .rev()
            .find(|(logger, _)| logger.as_deref().is_none_or(|l| l == node))
            .map(|(_, s)| *s)
            .unwrap_or(Severity::Info)
    }
}

/// `ns` as a node takes it: a leading `/`, no trailing one.
fn absolute_namespace(mut ns: String) -> String {
    if !ns.starts_with('/') {
        ns.insert(0, '/');
    }
    while ns.len() > 1 && ns.ends_with('/') {
        ns.pop();
    }
    ns
}

/// A namespace checked by the rules a node applies to its own (`-r
/// __ns:=NS`), for tools that write topic names without a node (a bag
/// recorder): the absolute form, or the reason it is not a ROS 2 name.
pub fn checked_namespace(ns: &str) -> Result<String, RosArgsError> {
    let ns = absolute_namespace(ns.to_string());
    ros2_client::NodeName::new(&ns, "node").map_err(|e| RosArgsError::BadName {
        what: "namespace",
        value: ns.clone(),
        reason: e.to_string(),
    })?;
    Ok(ns)
}

/// Expand a topic name to its fully qualified form: absolute names stay,
/// `~/x` is private to the node, anything else is relative to `ns`.
pub fn expand(node: &str, ns: &str, name: &str) -> String {
    let ns = ns.trim_end_matches('/');
    if name.starts_with('/') {
        name.to_string()
    } else if name == "~" {
        format!("{ns}/{node}")
    } else if let Some(rest) = name.strip_prefix("~/") {
        format!("{ns}/{node}/{rest}")
    } else {
        format!("{ns}/{name}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn sections_are_split_like_rcl() {
        let (user, ros) = split(&args(
            "--duration-s 3 --ros-args -p a:=1 -r __ns:=/x -- --verbose --ros-args --log-level debug",
        ));
        assert_eq!(user, args("--duration-s 3 --verbose"));
        assert_eq!(ros, args("-p a:=1 -r __ns:=/x --log-level debug"));
    }

    #[test]
    fn params_and_files_keep_their_order() {
        let r = RosArgs::parse(&args(
            "-p preset:=sfd --params-file f.yaml --param rotor_rig:node.real_time_factor:=0",
        ))
        .unwrap();
        assert_eq!(
            r.params,
            vec![
                ParamItem::Override {
                    node: None,
                    name: "preset".into(),
                    value: "sfd".into()
                },
                ParamItem::File("f.yaml".into()),
                ParamItem::Override {
                    node: Some("rotor_rig".into()),
                    name: "node.real_time_factor".into(),
                    value: "0".into()
                },
            ]
        );
    }

    #[test]
    fn values_may_contain_separators() {
        let r = RosArgs::parse(&args("-p note:=a:=b")).unwrap();
        assert_eq!(
            r.params,
            vec![ParamItem::Override {
                node: None,
                name: "note".into(),
                value: "a:=b".into()
            }]
        );
    }

    #[test]
    fn namespaces_are_checked_as_a_node_checks_its_own() {
        assert_eq!(checked_namespace("rig/").unwrap(), "/rig");
        assert_eq!(checked_namespace("/a/b").unwrap(), "/a/b");
        for bad in ["bad name", "/rig-x", "/rig.x"] {
            let e = checked_namespace(bad).unwrap_err().to_string();
            assert!(e.contains("namespace"), "{bad}: {e}");
        }
    }

    #[test]
    fn node_identity_and_topic_remaps() {
        let r = RosArgs::parse(&args(
            "-r __ns:=/other -r rotor_rig:__node:=rig2 -r displacement:=/probes -r other_node:state:=/x",
        ))
        .unwrap();
        let (name, ns) = r.node_identity("rotor_rig", "/rig").unwrap();
        assert_eq!((name.as_str(), ns.as_str()), ("rig2", "/other"));
        assert_eq!(r.resolve_topic("rig2", "/other", "displacement"), "/probes");
        assert_eq!(r.resolve_topic("rig2", "/other", "state"), "/other/state");
        assert_eq!(r.resolve_topic("rig2", "/other", "/clock"), "/clock");
        assert_eq!(r.resolve_topic("rig2", "/", "state"), "/state");
        assert_eq!(r.resolve_topic("n", "/a", "~/p"), "/a/n/p");
    }

    #[test]
    fn namespace_forms() {
        let r = RosArgs::parse(&args("-r __ns:=other/")).unwrap();
        assert_eq!(r.node_identity("rotor_rig", "/rig").unwrap().1, "/other");
        let r = RosArgs::parse(&args("-r __ns:=/")).unwrap();
        assert_eq!(r.node_identity("rotor_rig", "/rig").unwrap().1, "/");
        let r = RosArgs::parse(&args("-r __ns:=/bad-ns")).unwrap();
        assert!(r.node_identity("rotor_rig", "/rig").is_err());
    }

    #[test]
    fn errors_name_the_item() {
        for (a, want) in [
            ("-p", "needs a value"),
            ("-p nothing", "name:=value"),
            ("-r a:=", "from:=to"),
            ("--log-level loud", "loud"),
            ("--frobnicate", "frobnicate"),
        ] {
            let e = RosArgs::parse(&args(a)).unwrap_err().to_string();
            assert!(e.contains(want), "{a}: {e}");
        }
    }

    #[test]
    fn log_levels() {
        let r = RosArgs::parse(&args(
            "--log-level warn --log-level rotor_rig:=debug --disable-rosout-logs",
        ))
        .unwrap();
        assert_eq!(r.severity_for("rotor_rig"), Severity::Debug);
        assert_eq!(r.severity_for("other"), Severity::Warn);
        assert!(!r.rosout_logs && r.stdout_logs);
        assert_eq!(RosArgs::default().severity_for("x"), Severity::Info);
    }
}

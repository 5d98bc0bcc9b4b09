//! The values and descriptors the services answer from, shared between
//! the services' thread and the owner, and the descriptors' verdict on a
//! set.

use std::collections::BTreeMap;
use std::sync::mpsc::{SyncSender, TrySendError};
use std::sync::{Mutex, MutexGuard};

use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::ListParametersResult;
use ros2_client::ParameterValue;

use super::descriptor::{Descriptor, Range};

pub(super) fn type_name(v: &ParameterValue) -> &'static str {
    match v {
        ParameterValue::NotSet => "not set",
        ParameterValue::Boolean(_) => "bool",
        ParameterValue::Integer(_) => "integer",
        ParameterValue::Double(_) => "double",
        ParameterValue::String(_) => "string",
        ParameterValue::ByteArray(_) => "byte array",
        ParameterValue::BooleanArray(_) => "bool array",
        ParameterValue::IntegerArray(_) => "integer array",
        ParameterValue::DoubleArray(_) => "double array",
        ParameterValue::StringArray(_) => "string array",
    }
}

pub(super) fn same_type(a: &ParameterValue, b: &ParameterValue) -> bool {
    std::mem::discriminant(a) == std::mem::discriminant(b)
}

pub(super) struct Entry {
    pub(super) value: ParameterValue,
    pub(super) descriptor: Descriptor,
}

/// How a read-only refusal is worded (name, value asked for).
pub type ReadOnlyReason = dyn Fn(&str, &ParameterValue) -> String + Send + Sync;

pub(super) struct Store {
    pub(super) entries: BTreeMap<String, Entry>,
    pub(super) read_only_reason: Box<ReadOnlyReason>,
    /// Who is told of each change ([`super::RemoteParameters::watch`]).
    pub(super) watchers: Vec<SyncSender<(String, ParameterValue)>>,
}

impl Store {
    /// Tell the watchers that `name` is now `value`. A watcher that is
    /// gone is forgotten; one whose queue is full misses this change (a
    /// viewer reads the value again), so a slow watcher never holds a set.
    pub(super) fn changed(&mut self, name: &str, value: &ParameterValue) {
        self.watchers.retain(|w| {
            !matches!(
                w.try_send((name.to_string(), value.clone())),
                Err(TrySendError::Disconnected(_))
            )
        });
    }

    /// The descriptors' verdict on one set: `None` when it may go to the
    /// owner.
    pub(super) fn precheck(&self, name: &str, value: &ParameterValue) -> Option<String> {
        let Some(e) = self.entries.get(name) else {
            return Some(format!(
                "parameter '{name}' cannot be set because it was not declared"
            ));
        };
        if matches!(value, ParameterValue::NotSet) {
            return Some(format!("parameter '{name}' cannot be unset"));
        }
        if !same_type(&e.value, value) {
            return Some(format!(
                "Wrong parameter type, parameter {name} is of type {}, setting it to {} is not allowed.",
                type_name(&e.value),
                type_name(value)
            ));
        }
        if e.descriptor.read_only {
            return Some((self.read_only_reason)(name, value));
        }
        e.descriptor.range.and_then(|r| r.violation(name, value))
    }

    pub(super) fn describe(&self, name: &str) -> raw::ParameterDescriptor {
        let mut d = raw::ParameterDescriptor {
            name: name.to_string(),
            r#type: raw::ParameterType::NOT_SET,
            description: String::new(),
            additional_constraints: String::new(),
            read_only: false,
            dynamic_typing: false,
            floating_point_range: Vec::new(),
            integer_range: Vec::new(),
        };
        if let Some(e) = self.entries.get(name) {
            d.r#type = e.value.to_parameter_type() as u8;
            d.description = e.descriptor.description.clone();
            d.additional_constraints = e.descriptor.additional_constraints.clone();
            d.read_only = e.descriptor.read_only;
            match e.descriptor.range {
                Some(Range::Floating { from, to, step }) => {
                    d.floating_point_range.push(raw::FloatingPointRange {
                        from_value: from,
                        to_value: to,
                        step,
                    })
                }
                Some(Range::Integer { from, to, step }) => {
                    d.integer_range.push(raw::IntegerRange {
                        from_value: from,
                        to_value: to,
                        step: i64::try_from(step).unwrap_or(i64::MAX),
                    })
                }
                None => {}
            }
        }
        d
    }

    /// rclcpp's `list_parameters`: with no prefixes, names with fewer than
    /// `depth` dots (0: any); else names equal to a prefix or under
    /// `prefix.` within `depth` further levels; `prefixes` are the distinct
    /// namespaces of the names listed.
    pub(super) fn list(&self, prefixes: &[String], depth: u64) -> ListParametersResult {
        let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
        let mut out = ListParametersResult {
            names: Vec::new(),
            prefixes: Vec::new(),
        };
        for name in self.entries.keys() {
            let all = prefixes.is_empty() && within(name);
            let under = prefixes.iter().any(|p| {
                name == p
                    || name
                        .strip_prefix(p.as_str())
                        .and_then(|rest| rest.strip_prefix('.'))
                        .is_some_and(|rest| within(&format!(".{rest}")))
            });
            if all || under {
                out.names.push(name.clone());
                if let Some((ns, _)) = name.rsplit_once('.') {
                    if !out.prefixes.iter().any(|p| p == ns) {
                        out.prefixes.push(ns.to_string());
                    }
                }
            }
        }
        out
    }
}

pub(super) fn lock(store: &Mutex<Store>) -> MutexGuard<'_, Store> {
    // A panic while holding the lock leaves plain data behind: keep serving.
    store.lock().unwrap_or_else(|p| p.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store() -> Store {
        let mut entries = BTreeMap::new();
        for (name, value, d) in [
            (
                "rate",
                ParameterValue::Double(1.0),
                Descriptor::new("pace").range(Range::floating(0.0, 1000.0)),
            ),
            (
                "count",
                ParameterValue::Integer(3),
                Descriptor::new("n").range(Range::Integer {
                    from: 0,
                    to: 10,
                    step: 2,
                }),
            ),
            (
                "gravity",
                ParameterValue::Double(9.8),
                Descriptor::new("g").read_only(),
            ),
            ("a.b.c", ParameterValue::Boolean(true), Descriptor::new("x")),
            ("a.b", ParameterValue::Boolean(true), Descriptor::new("x")),
        ] {
            entries.insert(
                name.to_string(),
                Entry {
                    value,
                    descriptor: d,
                },
            );
        }
        Store {
            entries,
            read_only_reason: Box::new(|n, _| format!("{n} is read-only")),
            watchers: Vec::new(),
        }
    }

    #[test]
    fn descriptors_refuse_before_the_owner_sees_a_set() {
        let s = store();
        assert_eq!(s.precheck("rate", &ParameterValue::Double(5.0)), None);
        let e = s.precheck("rate", &ParameterValue::Double(-1.0)).unwrap();
        assert!(e.contains(">= 0") && e.contains("rate"), "{e}");
        let e = s
            .precheck("rate", &ParameterValue::Double(f64::NAN))
            .unwrap();
        assert!(e.contains("finite"), "{e}");
        let e = s.precheck("rate", &ParameterValue::Integer(5)).unwrap();
        assert!(e.contains("double") && e.contains("integer"), "{e}");
        assert_eq!(
            s.precheck("gravity", &ParameterValue::Double(1.0)).unwrap(),
            "gravity is read-only"
        );
        assert!(s
            .precheck("nothing", &ParameterValue::Double(1.0))
            .unwrap()
            .contains("not declared"));
        assert!(s.precheck("count", &ParameterValue::Integer(4)).is_none());
        assert!(s
            .precheck("count", &ParameterValue::Integer(5))
            .unwrap()
            .contains("steps"));
        assert!(s.precheck("count", &ParameterValue::Integer(12)).is_some());
        assert!(s.precheck("rate", &ParameterValue::NotSet).is_some());
    }

    #[test]
    fn describe_carries_the_descriptor() {
        let s = store();
        let d = s.describe("rate");
        assert_eq!(d.r#type, raw::ParameterType::DOUBLE);
        assert_eq!(d.description, "pace");
        assert!(!d.read_only);
        assert_eq!(d.floating_point_range.len(), 1);
        assert_eq!(d.floating_point_range[0].to_value, 1000.0);
        assert!(s.describe("gravity").read_only);
        assert_eq!(s.describe("count").integer_range[0].step, 2);
        assert_eq!(s.describe("nothing").r#type, raw::ParameterType::NOT_SET);
    }

    #[test]
    fn list_follows_rclcpp() {
        let s = store();
        let all = s.list(&[], 0);
        assert_eq!(all.names, ["a.b", "a.b.c", "count", "gravity", "rate"]);
        assert_eq!(all.prefixes, ["a", "a.b"]);
        assert_eq!(s.list(&[], 1).names, ["count", "gravity", "rate"]);
        // The separator after the prefix counts toward the depth.
        assert!(s.list(&["a".into()], 1).names.is_empty());
        assert_eq!(s.list(&["a".into()], 2).names, ["a.b"]);
        assert_eq!(s.list(&["a".into()], 0).names, ["a.b", "a.b.c"]);
    }
}

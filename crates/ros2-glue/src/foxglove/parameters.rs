//! The protocol's parameter capability over a node's parameter store: reads
//! from the store, sets as a `set_parameters` call would make them (the
//! descriptors' checks, then the owner's judgement).

use ::foxglove::websocket::{
    AnyClient, GetParametersResponder, Parameter, ParameterHandler, ParameterType,
    ParameterValue as Fv, SetParametersResponder,
};
use ros2_client::ParameterValue as Rv;

use crate::parameters::RemoteParameters;

/// Most parameters in one set request (the node's whole set is a few
/// hundred).
pub const MAX_SET: usize = 1024;

pub(super) struct Handler {
    remote: RemoteParameters,
    runtime: tokio::runtime::Handle,
}

impl Handler {
    pub(super) fn new(remote: RemoteParameters, runtime: tokio::runtime::Handle) -> Self {
        Self { remote, runtime }
    }
}

/// A ROS value as the protocol's (None for not set).
pub(super) fn to_protocol(name: String, value: Rv) -> Parameter {
    let (ty, value) = match value {
        Rv::NotSet => (None, None),
        Rv::Boolean(b) => (None, Some(Fv::Bool(b))),
        Rv::Integer(i) => (None, Some(Fv::Integer(i))),
        Rv::Double(d) => (Some(ParameterType::Float64), Some(Fv::Float64(d))),
        Rv::String(s) => (None, Some(Fv::String(s))),
        Rv::ByteArray(b) => (
            None,
            Some(Fv::Array(
                b.into_iter().map(|x| Fv::Integer(x.into())).collect(),
            )),
        ),
        Rv::BooleanArray(v) => (None, Some(Fv::Array(v.into_iter().map(Fv::Bool).collect()))),
        Rv::IntegerArray(v) => (
            None,
            Some(Fv::Array(v.into_iter().map(Fv::Integer).collect())),
        ),
        Rv::DoubleArray(v) => (
            Some(ParameterType::Float64Array),
            Some(Fv::Array(v.into_iter().map(Fv::Float64).collect())),
        ),
        Rv::StringArray(v) => (
            None,
            Some(Fv::Array(v.into_iter().map(Fv::String).collect())),
        ),
    };
    Parameter {
        name,
        r#type: ty,
        value,
    }
}

/// The protocol's value as the ROS value of a parameter declared as
/// `declared`. JSON numbers carry no type, so a whole number for a double
/// parameter is that double; anything else keeps its own type (and a
/// mismatch is refused by the store's type check, with its reason).
pub(super) fn to_ros(value: &Fv, declared: Option<&Rv>) -> Result<Rv, String> {
    let double = matches!(declared, Some(Rv::Double(_)));
    Ok(match value {
        Fv::Bool(b) => Rv::Boolean(*b),
        Fv::Integer(i) if double => Rv::Double(*i as f64),
        Fv::Integer(i) => Rv::Integer(*i),
        Fv::Float64(f) => Rv::Double(*f),
        Fv::String(s) => Rv::String(s.clone()),
        Fv::Array(_) | Fv::Dict(_) => {
            return Err("array and dictionary values are not settable here".to_string())
        }
    })
}

impl ParameterHandler for Handler {
    fn get(
        &self,
        _client: AnyClient,
        names: Vec<String>,
        _request_id: Option<String>,
        responder: GetParametersResponder,
    ) {
        let values = self.remote.get(&names);
        responder.respond(values.into_iter().map(|(n, v)| to_protocol(n, v)).collect());
    }

    fn set(
        &self,
        client: AnyClient,
        parameters: Vec<Parameter>,
        _request_id: Option<String>,
        responder: SetParametersResponder,
    ) {
        let remote = self.remote.clone();
        self.runtime.spawn(async move {
            let mut refusals = Vec::new();
            if parameters.len() > MAX_SET {
                refusals.push(format!(
                    "{} parameters beyond the first {MAX_SET} of one request ignored",
                    parameters.len() - MAX_SET
                ));
            }
            let mut items = Vec::new();
            for p in parameters.into_iter().take(MAX_SET) {
                let declared = remote.value_of(&p.name);
                match p.value.as_ref().map(|v| to_ros(v, declared.as_ref())) {
                    Some(Ok(v)) => items.push((p.name, v)),
                    Some(Err(why)) => refusals.push(format!("{}: {why}", p.name)),
                    None => refusals.push(format!("{}: cannot be unset", p.name)),
                }
            }
            let names: Vec<String> = items.iter().map(|(n, _)| n.clone()).collect();
            let results = remote.set(items).await;
            for (name, r) in names.iter().zip(results) {
                if let Err(why) = r {
                    refusals.push(format!("{name}: {why}"));
                }
            }
            if !refusals.is_empty() {
                client.send_warning(format!("parameters refused: {}", refusals.join("; ")));
            }
            // The values now: what was refused shows unchanged.
            let values = if names.is_empty() {
                Vec::new()
            } else {
                remote.get(&names)
            };
            responder.respond(values.into_iter().map(|(n, v)| to_protocol(n, v)).collect());
        });
    }
}

use super::parameters::{to_protocol, to_ros};
use super::*;
use ::foxglove::websocket::{ParameterType, ParameterValue as Fv};
use ros2_client::ParameterValue as Rv;

#[test]
fn a_whole_number_sets_a_double_parameter_and_nothing_else_changes_type() {
    let double = Rv::Double(1.0);
    let int = Rv::Integer(3);
    assert_eq!(to_ros(&Fv::Integer(5), Some(&double)), Ok(Rv::Double(5.0)));
    assert_eq!(to_ros(&Fv::Integer(5), Some(&int)), Ok(Rv::Integer(5)));
    // A fraction for an integer stays a double: the store refuses it.
    assert_eq!(to_ros(&Fv::Float64(2.5), Some(&int)), Ok(Rv::Double(2.5)));
    assert_eq!(to_ros(&Fv::Bool(true), None), Ok(Rv::Boolean(true)));
    assert!(to_ros(&Fv::Array(vec![]), Some(&double)).is_err());
}

#[test]
fn doubles_are_announced_as_float64_so_whole_values_stay_doubles() {
    let p = to_protocol("x".into(), Rv::Double(700.0));
    assert_eq!(p.r#type, Some(ParameterType::Float64));
    assert_eq!(p.value, Some(Fv::Float64(700.0)));
    let p = to_protocol("n".into(), Rv::Integer(7));
    assert_eq!(p.r#type, None);
    assert_eq!(p.value, Some(Fv::Integer(7)));
    assert_eq!(to_protocol("u".into(), Rv::NotSet).value, None);
}

#[tokio::test]
async fn a_channel_nobody_subscribed_costs_nothing_and_the_port_is_the_one_bound() {
    let spec = ChannelSpec {
        topic: "/t".into(),
        type_name: "pkg/msg/T".into(),
        schema: "int32 a\n".into(),
    };
    let config = BridgeConfig {
        address: "127.0.0.1".into(),
        port: 0,
    };
    let bridge = Bridge::start(&config, "test", std::slice::from_ref(&spec), &[], None)
        .await
        .expect("binds a free port");
    assert_ne!(bridge.port(), 0);
    assert_eq!(bridge.channel("/t"), Some(0));
    assert_eq!(bridge.channel("/u"), None);
    let tap = bridge.tap();
    assert!(!tap.wants(0));
    tap.publish(0, &7i32);
    tap.publish(5, &7i32);
    let s = bridge.stats();
    assert_eq!((s.sent, s.dropped, s.clients), (0, 0, 0));
    // The same port again is refused with the address named.
    let taken = BridgeConfig {
        port: bridge.port(),
        ..config
    };
    let e = Bridge::start(&taken, "again", &[spec], &[], None)
        .await
        .err()
        .expect("the port is taken");
    assert!(e.to_string().contains("127.0.0.1"), "{e}");
    bridge.stop().await;
}

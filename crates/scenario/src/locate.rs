//! The source line of a node in a YAML text, found by its path.
//!
//! serde_yaml keeps no positions in its value tree, but it does put the
//! position of the node being read on any error raised while reading it.
//! So the locator walks the document along the path, skipping everything
//! else, and raises an error when it reaches the node: that error's
//! location is the node's.

use serde::de::{self, DeserializeSeed, IgnoredAny, MapAccess, SeqAccess, Visitor};
use std::fmt;

/// One step of a path: a mapping key or a sequence index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seg<'a> {
    /// A key of a mapping.
    Key(&'a str),
    /// An element of a sequence.
    Index(usize),
}

const MARKER: &str = "\u{0}rotor-rig-locate\u{0}";

/// 1-based line of the node at `path` in `text`, if there is one.
pub fn line_of(text: &str, path: &[Seg<'_>]) -> Option<usize> {
    let de = serde_yaml::Deserializer::from_str(text);
    let found = (Locate { path }).deserialize(de);
    match found {
        Err(e) if e.to_string().contains(MARKER) => e.location().map(|l| l.line()),
        _ => None,
    }
}

struct Locate<'p, 'a> {
    path: &'p [Seg<'a>],
}

impl<'de> DeserializeSeed<'de> for Locate<'_, '_> {
    type Value = ();

    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        match self.path.split_first() {
            None => d.deserialize_any(Found),
            Some((seg, rest)) => d.deserialize_any(Walk { seg: *seg, rest }),
        }
    }
}

/// Raises the marker error from whatever node it is handed.
struct Found;

impl<'de> Visitor<'de> for Found {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any node")
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        Err(E::custom(MARKER))
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        Err(E::custom(MARKER))
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        Err(E::custom(MARKER))
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        Err(E::custom(MARKER))
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        Err(E::custom(MARKER))
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        Err(E::custom(MARKER))
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        Err(E::custom(MARKER))
    }
    fn visit_some<D: de::Deserializer<'de>>(self, _: D) -> Result<(), D::Error> {
        Err(de::Error::custom(MARKER))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<(), A::Error> {
        Err(de::Error::custom(MARKER))
    }
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<(), A::Error> {
        Err(de::Error::custom(MARKER))
    }
    fn visit_enum<A: de::EnumAccess<'de>>(self, _: A) -> Result<(), A::Error> {
        Err(de::Error::custom(MARKER))
    }
}

/// Follows one step of the path, skipping the rest of the node.
struct Walk<'p, 'a> {
    seg: Seg<'a>,
    rest: &'p [Seg<'a>],
}

impl<'de> Visitor<'de> for Walk<'_, '_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a mapping or a sequence")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        while let Some(key) = map.next_key::<KeyText>()? {
            if matches!(self.seg, Seg::Key(k) if key.0.as_deref() == Some(k)) {
                map.next_value_seed(Locate { path: self.rest })?;
            } else {
                map.next_value::<IgnoredAny>()?;
            }
        }
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut index = 0;
        loop {
            if self.seg == Seg::Index(index) {
                if seq.next_element_seed(Locate { path: self.rest })?.is_none() {
                    return Ok(());
                }
            } else if seq.next_element::<IgnoredAny>()?.is_none() {
                return Ok(());
            }
            index += 1;
        }
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        Ok(())
    }
}

/// A mapping key as text when it is a string, `None` for any other key.
struct KeyText(Option<String>);

impl<'de> de::Deserialize<'de> for KeyText {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = KeyText;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a key")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<KeyText, E> {
                Ok(KeyText(Some(s.to_string())))
            }
            fn visit_bool<E: de::Error>(self, _: bool) -> Result<KeyText, E> {
                Ok(KeyText(None))
            }
            fn visit_i64<E: de::Error>(self, _: i64) -> Result<KeyText, E> {
                Ok(KeyText(None))
            }
            fn visit_u64<E: de::Error>(self, _: u64) -> Result<KeyText, E> {
                Ok(KeyText(None))
            }
            fn visit_f64<E: de::Error>(self, _: f64) -> Result<KeyText, E> {
                Ok(KeyText(None))
            }
            fn visit_unit<E: de::Error>(self) -> Result<KeyText, E> {
                Ok(KeyText(None))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<KeyText, A::Error> {
                while seq.next_element::<IgnoredAny>()?.is_some() {}
                Ok(KeyText(None))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<KeyText, A::Error> {
                while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
                Ok(KeyText(None))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "\
# comment
duration: 5.0
speed:
  - { hold: 500.0, for: 1.0 }
  - ramp: 700.0
    rate: 50.0
events:

  - at: 1.0
    sfd: { hp_front: true }
  - { at: 2.0, defect: { present: false } }
";

    #[test]
    fn finds_lines_of_keys_and_elements() {
        assert_eq!(line_of(TEXT, &[Seg::Key("duration")]), Some(2));
        assert_eq!(line_of(TEXT, &[Seg::Key("speed"), Seg::Index(0)]), Some(4));
        assert_eq!(line_of(TEXT, &[Seg::Key("speed"), Seg::Index(1)]), Some(5));
        assert_eq!(
            line_of(TEXT, &[Seg::Key("speed"), Seg::Index(1), Seg::Key("rate")]),
            Some(6)
        );
        assert_eq!(line_of(TEXT, &[Seg::Key("events"), Seg::Index(0)]), Some(9));
        assert_eq!(
            line_of(
                TEXT,
                &[
                    Seg::Key("events"),
                    Seg::Index(0),
                    Seg::Key("sfd"),
                    Seg::Key("hp_front")
                ]
            ),
            Some(10)
        );
        assert_eq!(
            line_of(TEXT, &[Seg::Key("events"), Seg::Index(1)]),
            Some(11)
        );
        assert_eq!(line_of(TEXT, &[Seg::Key("events"), Seg::Index(2)]), None);
        assert_eq!(line_of(TEXT, &[Seg::Key("nothing")]), None);
        // A syntax error before the node: no line.
        assert_eq!(line_of("a: [1\nb: 2\n", &[Seg::Key("b")]), None);
    }
}

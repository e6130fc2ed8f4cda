//! CBOR codec (RFC 8949) for bus messages, with schema checking.
//!
//! The schema travels beside the bytes (in the Zenoh encoding, `application/cbor;skillbus.T/vN`);
//! [`decode`] refuses bytes whose schema or version is not the one the caller expects, and never
//! panics on arbitrary input.
//!
//! Encoding and the fast decoding path use cbor4ii, the fastest of ciborium, cbor4ii and
//! minicbor-serde on Transition and SkillDef (`benches/codec.rs`). cbor4ii (like minicbor-serde)
//! refuses floats written in a shorter width than the field (RFC 8949 preferred serialization,
//! which ciborium and other clients' libraries use), so a payload cbor4ii refuses is decoded again
//! with ciborium, which accepts every well-formed encoding: fast for our own payloads, correct for
//! everyone's.

use crate::msg::Message;

/// Why a payload could not be decoded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CodecError {
    #[error("payload has no schema; expected {expected}")]
    MissingSchema { expected: String },
    #[error("payload schema is {got}, expected {expected}")]
    WrongSchema { got: String, expected: String },
    #[error("payload is {schema} version {got}, expected version {expected}")]
    WrongVersion {
        schema: String,
        got: String,
        expected: u32,
    },
    #[error("invalid {schema} payload ({len} bytes): {reason}")]
    Invalid {
        schema: String,
        len: usize,
        reason: String,
    },
    #[error("cannot encode {schema}: {reason}")]
    Encode { schema: String, reason: String },
}

/// Encodes a message as CBOR.
pub fn encode<T: Message>(msg: &T) -> Result<Vec<u8>, CodecError> {
    let mut buf = Vec::with_capacity(128);
    encode_into(msg, &mut buf)?;
    Ok(buf)
}

/// Encodes a message as CBOR, appending to `buf`.
pub fn encode_into<T: Message>(msg: &T, buf: &mut Vec<u8>) -> Result<(), CodecError> {
    cbor4ii::serde::to_writer(buf, msg).map_err(|e| CodecError::Encode {
        schema: T::schema_id(),
        reason: e.to_string(),
    })
}

/// Checks `schema` (`skillbus.T/vN`, as carried by the encoding) against `T`.
pub fn check_schema<T: Message>(schema: Option<&str>) -> Result<(), CodecError> {
    let expected = T::schema_id();
    let Some(schema) = schema else {
        return Err(CodecError::MissingSchema { expected });
    };
    let (name, version) = schema.split_once("/v").unwrap_or((schema, ""));
    if name != T::SCHEMA {
        return Err(CodecError::WrongSchema {
            got: schema.to_owned(),
            expected,
        });
    }
    if version.parse::<u32>().ok() != Some(T::VERSION) {
        return Err(CodecError::WrongVersion {
            schema: T::SCHEMA.to_owned(),
            got: version.to_owned(),
            expected: T::VERSION,
        });
    }
    Ok(())
}

/// Decodes `bytes` as a `T`, after checking that `schema` names `T` at its current version.
pub fn decode<T: Message>(schema: Option<&str>, bytes: &[u8]) -> Result<T, CodecError> {
    check_schema::<T>(schema)?;
    decode_unchecked(bytes)
}

/// Decodes `bytes` as a `T` without a schema check (for stores that keep the schema elsewhere).
pub fn decode_unchecked<T: Message>(bytes: &[u8]) -> Result<T, CodecError> {
    cbor4ii::serde::from_slice(bytes).or_else(|_| {
        ciborium::from_reader(bytes).map_err(|e| CodecError::Invalid {
            schema: T::schema_id(),
            len: bytes.len(),
            reason: e.to_string(),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Action, Transition};

    fn transition() -> Transition {
        Transition {
            episode: 3,
            t: 17,
            state: vec![0.2, 0.9, 0.0, -0.1],
            action: Action::Discrete(2),
            reward: -5.0,
            next_state: vec![0.21, 0.89, 0.199, -0.1],
            terminal: false,
            truncated: false,
        }
    }

    #[test]
    fn round_trip() {
        let t = transition();
        let bytes = encode(&t).unwrap();
        let back: Transition = decode(Some("skillbus.Transition/v1"), &bytes).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn wrong_schema_names_both() {
        let bytes = encode(&transition()).unwrap();
        let err = decode::<Transition>(Some("skillbus.SkillDef/v1"), &bytes).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("skillbus.SkillDef/v1") && msg.contains("skillbus.Transition/v1"),
            "{msg}"
        );
        let err = decode::<Transition>(Some("skillbus.Transition/v7"), &bytes).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("version 7") && msg.contains("expected version 1"),
            "{msg}"
        );
        assert!(matches!(
            decode::<Transition>(None, &bytes),
            Err(CodecError::MissingSchema { .. })
        ));
    }

    #[test]
    fn shortest_form_floats_from_other_encoders_decode() {
        // ciborium writes 0.0 as a half-precision float and -5.0 as f16 too (preferred
        // serialization); a Python or JS client may do the same.
        let t = transition();
        let mut bytes = Vec::new();
        ciborium::into_writer(&t, &mut bytes).unwrap();
        assert!(
            cbor4ii::serde::from_slice::<Transition>(&bytes).is_err(),
            "fast path alone refuses it"
        );
        assert_eq!(decode_unchecked::<Transition>(&bytes).unwrap(), t);
    }

    #[test]
    fn truncated_bytes_are_an_error() {
        let bytes = encode(&transition()).unwrap();
        for n in 0..bytes.len() {
            assert!(
                decode_unchecked::<Transition>(&bytes[..n]).is_err(),
                "prefix {n}"
            );
        }
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..512)) {
            let _ = decode_unchecked::<Transition>(&bytes);
            let _ = decode_unchecked::<crate::msg::SkillDef>(&bytes);
            let _ = decode_unchecked::<crate::msg::EnvSpec>(&bytes);
        }

        #[test]
        fn mutated_payloads_never_panic(idx in 0usize..200, byte in proptest::num::u8::ANY) {
            let mut bytes = encode(&transition()).unwrap();
            let i = idx % bytes.len();
            bytes[i] = byte;
            let _ = decode_unchecked::<Transition>(&bytes);
        }
    }
}

//! Support for the system tests: the shared test support crate (real `skillbus` processes on
//! loopback, hub sessions, collectors, fixtures), under the name the tests use.

pub use skillbus_test_support::*;

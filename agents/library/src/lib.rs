//! skillbus-library: the skill library store (SQLite persistence, query semantics, bus service).

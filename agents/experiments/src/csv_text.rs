//! The one writer of the studies' own CSVs (their columns are documented in
//! [`format`](mod@crate::format)): rows of text fields through the csv crate, which quotes a
//! field only when it must (a comma, a quote or a line break in it), so numbers and identifiers
//! are written as they are formatted.

/// A CSV being written into memory: a header, then rows of as many fields.
#[derive(Debug)]
pub struct CsvText {
    writer: csv::Writer<Vec<u8>>,
    error: Option<csv::Error>,
}

impl CsvText {
    /// A CSV with the columns `header`.
    pub fn new(header: &[&str]) -> CsvText {
        let mut t = CsvText {
            writer: csv::Writer::from_writer(Vec::new()),
            error: None,
        };
        t.row(header);
        t
    }

    /// Appends a row (it must have as many fields as the header).
    pub fn row<I>(&mut self, fields: I)
    where
        I: IntoIterator,
        I::Item: AsRef<[u8]>,
    {
        if self.error.is_none()
            && let Err(e) = self.writer.write_record(fields)
        {
            self.error = Some(e);
        }
    }

    /// The text written.
    ///
    /// # Errors
    /// A row had another number of fields than the header (the first such error).
    pub fn finish(self) -> Result<String, csv::Error> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let bytes = self.writer.into_inner().map_err(|e| e.into_error())?;
        String::from_utf8(bytes).map_err(|e| csv::Error::from(std::io::Error::other(e)))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn fields_are_quoted_only_when_they_must_be() {
        let mut t = CsvText::new(&["a", "b", "c"]);
        t.row(["1", "-0.5", "x-y_z"]);
        t.row(["NaN", "a,b", "say \"hi\""]);
        t.row(["", "", ""]);
        assert_eq!(
            t.finish().unwrap(),
            "a,b,c\n1,-0.5,x-y_z\nNaN,\"a,b\",\"say \"\"hi\"\"\"\n,,\n"
        );
    }

    #[test]
    fn a_short_row_is_an_error() {
        let mut t = CsvText::new(&["a", "b"]);
        t.row(["1"]);
        assert!(t.finish().is_err());
    }
}

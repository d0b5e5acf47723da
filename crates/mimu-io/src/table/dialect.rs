//! The text conventions of a CSV: separator (comma, semicolon, tab or runs of blanks), quoted
//! cells, a UTF-8 byte-order mark and CRLF line ends.

/// How cells are separated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Separator {
    /// `,`
    Comma,
    /// `;` (cells may use `,` as the decimal separator)
    Semicolon,
    /// a tab
    Tab,
    /// runs of spaces or tabs (leading and trailing blanks ignored)
    Whitespace,
}

impl Separator {
    /// Detects the separator from the header line: the most frequent of `,` `;` tab outside
    /// quotes; blanks between cells when there is none of them; comma for a single column.
    ///
    /// # Examples
    /// ```
    /// use mimu_io::table::dialect::Separator;
    /// assert_eq!(Separator::detect("t;gx;gy;gz"), Separator::Semicolon);
    /// assert_eq!(Separator::detect("t\tgx\tgy"), Separator::Tab);
    /// assert_eq!(Separator::detect("  t   gx  gy"), Separator::Whitespace);
    /// assert_eq!(Separator::detect("\"a,b\";c"), Separator::Semicolon);
    /// assert_eq!(Separator::detect("gx [deg/s],gy [deg/s]"), Separator::Comma);
    /// ```
    pub fn detect(header: &str) -> Separator {
        let (mut comma, mut semi, mut tab) = (0, 0, 0);
        let mut quoted = false;
        for c in header.chars() {
            match c {
                '"' => quoted = !quoted,
                ',' if !quoted => comma += 1,
                ';' if !quoted => semi += 1,
                '\t' if !quoted => tab += 1,
                _ => {}
            }
        }
        if comma == 0 && semi == 0 && tab == 0 {
            return if header.trim().contains([' ']) && !header.contains(['[', '(']) {
                Separator::Whitespace
            } else {
                Separator::Comma
            };
        }
        if semi > comma && semi >= tab {
            Separator::Semicolon
        } else if tab > comma && tab > semi {
            Separator::Tab
        } else {
            Separator::Comma
        }
    }

    /// Whether numbers may use `,` as the decimal separator.
    pub fn decimal_comma(self) -> bool {
        self == Separator::Semicolon
    }

    /// The name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Separator::Comma => "comma",
            Separator::Semicolon => "semicolon",
            Separator::Tab => "tab",
            Separator::Whitespace => "whitespace",
        }
    }
}

/// Splits `line` into cells (byte ranges, surrounding quotes removed, blanks trimmed) into
/// `cells` (reused).
///
/// # Examples
/// ```
/// use mimu_io::table::dialect::{split, Separator};
/// let line = b" 1 , \"a,b\" ,3";
/// let mut cells = Vec::new();
/// split(line, Separator::Comma, &mut cells);
/// let text: Vec<&[u8]> = cells.iter().map(|r| &line[r.clone()]).collect();
/// assert_eq!(text, vec![&b"1"[..], b"a,b", b"3"]);
/// split(b"  1  2\t3 ", Separator::Whitespace, &mut cells);
/// assert_eq!(cells.len(), 3);
/// ```
pub fn split(line: &[u8], sep: Separator, cells: &mut Vec<std::ops::Range<usize>>) {
    cells.clear();
    if sep == Separator::Whitespace {
        let mut i = 0;
        while i < line.len() {
            while i < line.len() && (line[i] == b' ' || line[i] == b'\t') {
                i += 1;
            }
            if i == line.len() {
                break;
            }
            let start = i;
            while i < line.len() && line[i] != b' ' && line[i] != b'\t' {
                i += 1;
            }
            cells.push(unquote(line, start, i));
        }
        return;
    }
    let s = match sep {
        Separator::Comma => b',',
        Separator::Semicolon => b';',
        _ => b'\t',
    };
    if !line.contains(&b'"') {
        let mut start = 0;
        for (i, &b) in line.iter().enumerate() {
            if b == s {
                cells.push(trim(line, start, i));
                start = i + 1;
            }
        }
        cells.push(trim(line, start, line.len()));
        return;
    }
    let mut start = 0;
    let mut quoted = false;
    for (i, &b) in line.iter().enumerate() {
        if b == b'"' {
            quoted = !quoted;
        } else if b == s && !quoted {
            cells.push(unquote(line, start, i));
            start = i + 1;
        }
    }
    cells.push(unquote(line, start, line.len()));
}

fn trim(line: &[u8], mut a: usize, mut b: usize) -> std::ops::Range<usize> {
    while a < b && line[a].is_ascii_whitespace() {
        a += 1;
    }
    while b > a && line[b - 1].is_ascii_whitespace() {
        b -= 1;
    }
    a..b
}

fn unquote(line: &[u8], a: usize, b: usize) -> std::ops::Range<usize> {
    let r = trim(line, a, b);
    if r.len() >= 2 && line[r.start] == b'"' && line[r.end - 1] == b'"' {
        trim(line, r.start + 1, r.end - 1)
    } else {
        r
    }
}

/// A header cell as text: quotes removed, `""` inside quotes turned into `"`.
pub fn cell_text(line: &[u8], range: std::ops::Range<usize>) -> String {
    String::from_utf8_lossy(&line[range]).replace("\"\"", "\"")
}

/// Removes a UTF-8 byte-order mark.
pub fn strip_bom(line: &[u8]) -> &[u8] {
    line.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(line)
}

//! Checks of a config file's raw text before the YAML parser sees it: a leading byte-order mark
//! is dropped (as YAML 1.2 allows), characters YAML forbids are reported at their own line and
//! column (the parser reports only a byte offset), and the nesting depth is capped, because the
//! YAML scanner's cost grows with the square of the flow-collection depth (a 200 KB file of
//! 100 000 nested `[` took 122 s to reject).

/// The deepest nesting of collections (block and flow levels together) a config may have.
/// `pipeline.yaml` needs 5 (`profiles.quick.stages.alternatives.objectives`); this allows much
/// more and stays linear for the YAML scanner.
pub const MAX_NESTING: usize = 64;

/// A problem of the raw text, at a 1-based line and column (in characters).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TextIssue {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// `text` without a leading byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Is `c` outside YAML 1.2's printable set (§5.1: tab, LF, CR, x20–x7E, x85, xA0–xD7FF,
/// xE000–xFFFD, x10000–x10FFFF)?
fn forbidden(c: char) -> bool {
    let u = c as u32;
    (u < 0x20 && !matches!(c, '\t' | '\n' | '\r'))
        || u == 0x7f
        || ((0x80..=0x9f).contains(&u) && u != 0x85)
        || u == 0xfffe
        || u == 0xffff
}

/// Check `text` (without its byte-order mark): no forbidden character, nesting at most
/// [`MAX_NESTING`]. Linear in the length of the text.
pub fn check(text: &str) -> Result<(), TextIssue> {
    for (i, line) in text.split('\n').enumerate() {
        if let Some((col, c)) = line.chars().enumerate().find(|&(_, c)| forbidden(c)) {
            return Err(TextIssue {
                line: i + 1,
                column: col + 1,
                message: format!(
                    "the control character U+{:04X} is not allowed in YAML",
                    c as u32
                ),
            });
        }
    }
    check_nesting(text)
}

/// Block levels (from indentation and `- ` indicators) plus flow levels (`[`, `{` outside quoted
/// scalars and comments) must stay at most [`MAX_NESTING`].
fn check_nesting(text: &str) -> Result<(), TextIssue> {
    let mut flow = 0usize;
    let mut block: Vec<usize> = Vec::new();
    // Inside a block scalar (`|`, `>`): lines indented more than this are its content.
    let mut scalar_indent: Option<usize> = None;
    let too_deep = |line: usize, column: usize| TextIssue {
        line,
        column,
        message: format!("collections are nested more than {MAX_NESTING} levels deep"),
    };
    for (i, line) in text.split('\n').enumerate() {
        let chars: Vec<char> = line.trim_end_matches('\r').chars().collect();
        let indent = chars.iter().take_while(|&&c| c == ' ').count();
        let blank = indent == chars.len() || chars[indent] == '#';
        if let Some(s) = scalar_indent {
            if blank || indent > s {
                continue;
            }
            scalar_indent = None;
        }
        if blank {
            continue;
        }
        let mut col = indent;
        if flow == 0 {
            while block.last().is_some_and(|&b| b >= indent) {
                block.pop();
            }
            block.push(indent);
            // Compact sequences: `- - - x` opens a level per indicator.
            while col + 1 < chars.len() && chars[col] == '-' && chars[col + 1] == ' ' {
                col += 2;
                while col < chars.len() && chars[col] == ' ' {
                    col += 1;
                }
                block.push(col);
            }
            if block.len() > MAX_NESTING {
                return Err(too_deep(i + 1, col + 1));
            }
        }
        let mut quote: Option<char> = None;
        let mut prev = ' ';
        let mut last_significant = ' ';
        let mut k = col;
        while k < chars.len() {
            let c = chars[k];
            match quote {
                Some('\'') if c == '\'' => {
                    if chars.get(k + 1) == Some(&'\'') {
                        k += 1;
                    } else {
                        quote = None;
                    }
                }
                Some('"') if c == '\\' => k += 1,
                Some('"') if c == '"' => quote = None,
                Some(_) => {}
                None => match c {
                    '#' if prev == ' ' || prev == '\t' => break,
                    '\'' | '"'
                        if flow > 0
                            || matches!(
                                last_significant,
                                ':' | '-' | ' ' | ',' | '[' | '{' | '?'
                            ) =>
                    {
                        quote = Some(c)
                    }
                    // In block context a `[` or `{` opens a collection only where a value starts;
                    // inside a flow collection it always does.
                    '[' | '{' if flow > 0 || matches!(last_significant, ':' | '-' | ' ' | '?') => {
                        flow += 1;
                        if flow + block.len() > MAX_NESTING {
                            return Err(too_deep(i + 1, k + 1));
                        }
                    }
                    ']' | '}' if flow > 0 => flow -= 1,
                    _ => {}
                },
            }
            if !c.is_whitespace() {
                last_significant = c;
            }
            prev = c;
            k += 1;
        }
        // `key: |` or `- >-` starts a block scalar.
        if flow == 0 && quote.is_none() {
            let rest: String = chars[col..].iter().collect();
            let rest = rest.split(" #").next().unwrap_or("").trim_end();
            let indicator = rest
                .trim_end_matches(|c: char| c.is_ascii_digit() || c == '-' || c == '+')
                .trim_end();
            if indicator.ends_with(": |")
                || indicator.ends_with(": >")
                || indicator == "|"
                || indicator == ">"
            {
                scalar_indent = Some(indent);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_config_passes() {
        let text = include_str!("../../pipeline.yaml");
        assert_eq!(check(text), Ok(()));
    }

    #[test]
    fn deep_flow_and_block_nesting_are_refused_at_their_place() {
        let ok = format!(
            "a: {}{}\n",
            "[".repeat(MAX_NESTING - 1),
            "]".repeat(MAX_NESTING - 1)
        );
        assert_eq!(check(&ok), Ok(()));
        let deep = format!("a: {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
        let e = check(&deep).unwrap_err();
        assert_eq!((e.line, e.column), (1, 4 + MAX_NESTING - 1), "{e:?}");
        let block = format!("a:\n{}x\n", "- ".repeat(MAX_NESTING + 1));
        assert_eq!(check(&block).unwrap_err().line, 2);
        let indented: String = (0..MAX_NESTING + 1)
            .map(|i| format!("{}k{i}:\n", " ".repeat(i)))
            .collect();
        assert_eq!(check(&indented).unwrap_err().line, MAX_NESTING + 1);
    }

    #[test]
    fn brackets_in_scalars_comments_and_block_scalars_do_not_count() {
        let many = "x[".repeat(200);
        let text = format!(
            "a: '{many}'\nb: \"{many}\"\nc: {many}\n# {many}\nd: |\n  {many}\n  {{{{{{\ne: 1\n"
        );
        assert_eq!(check(&text), Ok(()));
    }

    #[test]
    fn control_characters_are_reported_at_their_line_and_column() {
        let e = check("a: 1\nb:\n  c: \u{0}2\n").unwrap_err();
        assert_eq!((e.line, e.column), (3, 6));
        assert!(e.message.contains("U+0000"), "{}", e.message);
        assert_eq!(check("a: \"tab\there\"\r\n"), Ok(()));
        assert_eq!(strip_bom("\u{feff}a: 1"), "a: 1");
    }
}

use super::*;

fn heads(text: &str) -> Vec<String> {
    let doc = Document::parse(text).expect("parses");
    doc.roots()
        .map(|e| e.head().unwrap_or("").to_owned())
        .collect()
}

#[test]
fn several_top_level_predicates_without_separators() {
    let text = "(time (now 12.34))(GS (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))(syn)";
    assert_eq!(heads(text), ["time", "GS", "syn"]);
    let doc = Document::parse(text).unwrap();
    let gs = doc.roots().nth(1).unwrap();
    assert_eq!(gs.offset(), 18);
    assert_eq!(gs.text(), "(GS (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))");
    let args: Vec<_> = gs.args().map(|a| a.head().unwrap()).collect();
    assert_eq!(args, ["sl", "sr", "t", "pm"]);
    let pm = gs.args().nth(3).unwrap();
    assert_eq!(pm.args().next().unwrap().atom(), Some("BeforeKickOff"));
}

#[test]
fn any_whitespace_and_quoted_strings() {
    let text = " \t(say\r\n \"a b\\\"c\" ) \n(x\0y)\0";
    let doc = Document::parse(text).unwrap();
    let roots: Vec<_> = doc.roots().collect();
    assert_eq!(roots.len(), 2);
    let say = roots[0].args().next().unwrap();
    assert!(say.is_quoted());
    assert_eq!(say.string(), Some("a b\\\"c"));
    assert_eq!(say.atom(), None);
    assert_eq!(say.text(), "\"a b\\\"c\"");
    let x: Vec<_> = roots[1].items().map(|e| e.atom().unwrap()).collect();
    assert_eq!(x, ["x", "y"]);
}

#[test]
fn empty_lists_atoms_and_nested_heads() {
    let doc = Document::parse("()(())atom((a) b)").unwrap();
    let roots: Vec<_> = doc.roots().collect();
    assert_eq!(roots.len(), 4);
    assert!(roots[0].is_list() && roots[0].items().next().is_none());
    assert_eq!(roots[1].items().count(), 1);
    assert_eq!(roots[2].atom(), Some("atom"));
    assert_eq!(roots[3].head(), None, "a list-headed list has no name");
}

#[test]
fn owned_tree_round_trips() {
    let text = "(See (F1L (pol 18.67 53.63 -5.01)) (L (pol 1 2 3) (pol 4 5 6)))(say \"x y\")";
    let items = Sexp::parse_message(text).unwrap();
    let mut out = String::new();
    write_message(&mut out, &items);
    assert_eq!(out, text);
}

#[test]
fn adjacent_top_level_atoms_stay_apart() {
    let items = Sexp::parse_message("a b(c)d \"e\"f").unwrap();
    let mut out = String::new();
    write_message(&mut out, &items);
    assert_eq!(out, "a b(c)d\"e\"f");
    assert_eq!(Sexp::parse_message(&out).unwrap(), items);
}

#[test]
fn errors_say_what_and_where() {
    let cases: [(&str, usize, ErrorKind); 5] = [
        ("(say (bad)(syn)", 0, ErrorKind::Unclosed),
        ("(a))", 3, ErrorKind::UnexpectedClose),
        ("(a \"open)", 3, ErrorKind::UnclosedString),
        ("(a)(b (c)", 3, ErrorKind::Unclosed),
        (")", 0, ErrorKind::UnexpectedClose),
    ];
    for (text, offset, kind) in cases {
        let err = Document::parse(text).unwrap_err();
        assert_eq!(err, ParseError::new(offset, kind), "{text}");
    }
    let deep = "(".repeat(MAX_DEPTH + 1);
    assert_eq!(
        Document::parse(&deep).unwrap_err(),
        ParseError::new(MAX_DEPTH, ErrorKind::TooDeep(MAX_DEPTH))
    );
    let bytes = b"(say \xff)";
    assert_eq!(
        Document::parse_bytes(bytes).unwrap_err(),
        ParseError::new(5, ErrorKind::InvalidUtf8)
    );
}

#[test]
fn plain_atoms() {
    assert!(is_plain_atom("hello1"));
    assert!(is_plain_atom("-0.00"));
    for bad in ["", "a b", "a(", "a)", "a\"", "a\tb"] {
        assert!(!is_plain_atom(bad), "{bad:?}");
    }
}

use super::*;

#[test]
fn escapes_markup() {
    assert_eq!(
        escape("a <b> & \"c\" 'd'"),
        "a &lt;b&gt; &amp; &quot;c&quot; &#39;d&#39;"
    );
}

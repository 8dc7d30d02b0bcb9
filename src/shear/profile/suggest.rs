//! "Did you mean …?" for a misspelt key or section: the nearest allowed name by edit
//! distance, when it is near enough to be a slip of the keyboard.

/// Edits (insert, delete, substitute, swap two neighbours) turning `a` into `b`: the
/// optimal-string-alignment form of the Damerau–Levenshtein distance.
pub(super) fn distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    // rows[i][j]: the distance between a[..i] and b[..j] (keys are short: keep every row).
    let mut rows = vec![(0..=b.len()).collect::<Vec<_>>()];
    for i in 1..=a.len() {
        let mut row = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let prev = &rows[i - 1];
            let cost = usize::from(a[i - 1] != b[j - 1]);
            row[j] = (prev[j] + 1).min(row[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                row[j] = row[j].min(rows[i - 2][j - 2] + 1);
            }
        }
        rows.push(row);
    }
    rows[a.len()][b.len()]
}

/// The allowed name nearest `typed`, if within 2 edits or a third of its length, whichever
/// is more, and fewer edits than it has characters (so `x` suggests nothing); the first in
/// `allowed` order on a tie.
pub(super) fn nearest<'a>(typed: &str, allowed: &[&'a str]) -> Option<&'a str> {
    let len = typed.chars().count();
    let limit = (len / 3).max(2).min(len.saturating_sub(1));
    allowed
        .iter()
        .map(|&name| (distance(typed, name), name))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, name)| name)
}

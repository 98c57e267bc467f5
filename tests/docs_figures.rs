//! Figures in the docs come from the tool (issue 18, item 6): every fenced block that follows a
//! `<!-- output of: uavplan ARGS -->` line in `docs/*.md` or `README.md` is what `uavplan
//! ARGS` prints. The command is run in a temporary directory and every non-empty line of the
//! block must be a line of its output.

use std::path::Path;
use std::process::Command;

const MARKER: &str = "<!-- output of: uavplan ";

/// `(file, args, quoted lines)` for every marked block.
fn quoted_outputs() -> Vec<(String, Vec<String>, Vec<String>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.push(root.join("README.md"));
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("read");
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some(rest) = line.trim().strip_prefix(MARKER) else { continue };
            let args: Vec<String> =
                rest.strip_suffix("-->").expect("a closed marker").split_whitespace().map(str::to_string).collect();
            assert!(
                lines.get(i + 1).is_some_and(|l| l.starts_with("```")),
                "{}: a block follows the marker",
                f.display()
            );
            let block: Vec<String> = lines[i + 2..]
                .iter()
                .take_while(|l| !l.starts_with("```"))
                .filter(|l| !l.trim().is_empty())
                .map(|l| l.trim_end().to_string())
                .collect();
            assert!(!block.is_empty(), "{}: an empty block after {line}", f.display());
            out.push((f.file_name().expect("name").to_string_lossy().into_owned(), args, block));
        }
    }
    out
}

#[test]
fn every_quoted_output_in_the_docs_is_what_the_tool_prints() {
    let quoted = quoted_outputs();
    // the export figures of docs/geo.md are among them (they had gone stale: 64 m quoted,
    // 16 m printed)
    assert!(
        quoted.iter().any(|(f, a, _)| f == "geo.md" && a.iter().any(|x| x.ends_with(".plan"))),
        "docs/geo.md quotes no .plan export"
    );
    for (file, args, block) in quoted {
        let dir = tempfile::tempdir().expect("temp dir");
        let out =
            Command::new(env!("CARGO_BIN_EXE_uavplan")).args(&args).current_dir(dir.path()).output().expect("run");
        assert!(out.status.success(), "{file}: uavplan {}: {}", args.join(" "), String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8_lossy(&out.stdout);
        let printed: Vec<&str> = stdout.lines().map(str::trim_end).collect();
        for line in &block {
            assert!(
                printed.contains(&line.as_str()),
                "{file}: `uavplan {}` no longer prints\n{line}\nit prints:\n{stdout}",
                args.join(" ")
            );
        }
    }
}

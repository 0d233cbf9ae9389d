//! Which shard this process is: `--shard I/N`, or `--shard auto` from an array job's
//! environment (Slurm, a Kubernetes Indexed Job, AWS Batch). The messages name this command
//! line's flags, so they live here, not in the library.

use reentry::campaign::shard::Shard;
use reentry::campaign::spec::MAX_SHARDS;

/// Parses `I/N` with 0 ≤ I < N.
pub(super) fn parse(s: &str) -> Result<Shard, String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("--shard '{s}': expected I/N (e.g. 0/4) or auto"))?;
    let index: u64 = i
        .trim()
        .parse()
        .map_err(|_| format!("--shard '{s}': shard index '{i}' is not a non-negative integer"))?;
    let count: u64 = n
        .trim()
        .parse()
        .map_err(|_| format!("--shard '{s}': shard count '{n}' is not a positive integer"))?;
    if count == 0 {
        return Err(format!("--shard '{s}': the shard count must be at least 1"));
    }
    if count > MAX_SHARDS {
        return Err(format!(
            "--shard '{s}': at most {MAX_SHARDS} shards (a shard beyond the batch count owns no batch)"
        ));
    }
    if index >= count {
        return Err(format!(
            "--shard '{s}': the index must be below the count (0 ≤ I < {count})"
        ));
    }
    Ok(Shard { index, count })
}

/// The shard of this array task, from the batch system's environment:
/// Slurm (`SLURM_ARRAY_TASK_ID` with `_COUNT`, `_MIN`, `_STEP`), a Kubernetes Indexed Job
/// (`JOB_COMPLETION_INDEX`, count from `--shards`), or AWS Batch
/// (`AWS_BATCH_JOB_ARRAY_INDEX`, `AWS_BATCH_JOB_ARRAY_SIZE`).
pub(super) fn from_env(
    env: impl Fn(&str) -> Option<String>,
    shards: Option<u64>,
) -> Result<Shard, String> {
    let num = |name: &str| -> Result<Option<u64>, String> {
        match env(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<u64>()
                .map(Some)
                .map_err(|_| format!("{name}='{v}' is not a non-negative integer")),
        }
    };
    if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        let count =
            match (num("SLURM_ARRAY_TASK_COUNT")?, shards) {
                (Some(c), Some(s)) if c != s => {
                    return Err(format!(
                    "--shards {s} contradicts SLURM_ARRAY_TASK_COUNT={c}; drop --shards under Slurm"
                ))
                }
                (Some(c), _) => c,
                (None, Some(s)) => s,
                (None, None) => return Err(
                    "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not; pass --shards N"
                        .into(),
                ),
            };
        if id < min || (id - min) % step != 0 {
            return Err(format!(
                "SLURM_ARRAY_TASK_ID={id} is not on the array's range (min {min}, step {step}); \
                 use an array of the form --array=A-B or --array=A-B:S"
            ));
        }
        return checked((id - min) / step, count, "SLURM_ARRAY_TASK_ID");
    }
    if let Some(id) = num("JOB_COMPLETION_INDEX")? {
        let count = shards.ok_or("JOB_COMPLETION_INDEX is set (Kubernetes Indexed Job) but gives no count: pass --shards N (the Job's completions)")?;
        return checked(id, count, "JOB_COMPLETION_INDEX");
    }
    if let Some(id) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
        let count = match (num("AWS_BATCH_JOB_ARRAY_SIZE")?, shards) {
            (Some(c), _) => c,
            (None, Some(s)) => s,
            (None, None) => return Err("AWS_BATCH_JOB_ARRAY_INDEX is set but AWS_BATCH_JOB_ARRAY_SIZE is not; pass --shards N".into()),
        };
        return checked(id, count, "AWS_BATCH_JOB_ARRAY_INDEX");
    }
    Err(
        "--shard auto: no array-job index in the environment (looked for SLURM_ARRAY_TASK_ID, \
         JOB_COMPLETION_INDEX and AWS_BATCH_JOB_ARRAY_INDEX); use --shard I/N outside an array job"
            .into(),
    )
}

fn checked(index: u64, count: u64, var: &str) -> Result<Shard, String> {
    if count == 0 || index >= count {
        return Err(format!(
            "{var} gives shard {index} of {count}, outside 0..{count}"
        ));
    }
    if count > MAX_SHARDS {
        return Err(format!("{var} gives {count} shards; at most {MAX_SHARDS}"));
    }
    Ok(Shard { index, count })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn parses_explicit_shards() {
        assert_eq!(parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        assert!(parse("4/4").is_err());
        assert!(parse("0/0").is_err());
        assert!(parse("x/4").is_err());
        assert!(parse("3").is_err());
        assert!(parse("0/1000000").is_ok());
        assert!(parse("0/1000001").is_err());
        assert!(parse("0/18446744073709551615").is_err());
    }

    #[test]
    fn slurm_ranges_one_based_and_stepped() {
        let e = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
        ]);
        assert_eq!(from_env(e, None).unwrap(), Shard { index: 3, count: 4 });
        let e = env(&[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]);
        assert_eq!(from_env(e, None).unwrap(), Shard { index: 0, count: 4 });
        // --array=0-10:2 → ids 0,2,…,10: six tasks.
        let e = env(&[
            ("SLURM_ARRAY_TASK_ID", "8"),
            ("SLURM_ARRAY_TASK_COUNT", "6"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ]);
        assert_eq!(from_env(e, None).unwrap(), Shard { index: 4, count: 6 });
        // --array=1-5:2 → ids 1,3,5; an id off that range is refused.
        let stepped = |id: &'static str| {
            env(&[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
            ])
        };
        assert_eq!(
            from_env(stepped("5"), None).unwrap(),
            Shard { index: 2, count: 3 }
        );
        assert!(from_env(stepped("4"), None).is_err());
    }

    #[test]
    fn kubernetes_and_aws() {
        let e = env(&[("JOB_COMPLETION_INDEX", "2")]);
        assert_eq!(from_env(&e, Some(5)).unwrap(), Shard { index: 2, count: 5 });
        assert!(from_env(&e, None).unwrap_err().contains("--shards"));
        let e = env(&[
            ("AWS_BATCH_JOB_ARRAY_INDEX", "9"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "10"),
        ]);
        assert_eq!(
            from_env(e, None).unwrap(),
            Shard {
                index: 9,
                count: 10
            }
        );
    }

    #[test]
    fn nothing_set_is_a_clear_error() {
        let err = from_env(env(&[]), Some(4)).unwrap_err();
        assert!(err.contains("SLURM_ARRAY_TASK_ID") && err.contains("JOB_COMPLETION_INDEX"));
    }
}

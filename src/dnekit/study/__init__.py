"""Layer 5, study: the paper's robustness study and its tables. The experiments (`experiments`),
the synthetic specimens, the tables, agreement of protocols, the fold sweep, claims,
diet comparisons, figures, the summary, and the sample sheet and settings the workflow
reads. The workflow's rules and scripts use this layer and those below it."""

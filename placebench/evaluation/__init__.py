"""The judge: success definitions and metrics (reads ground truth; no pipeline stage may)."""

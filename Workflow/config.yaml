# Configuration of the cohort workflow (Workflow/Snakefile). Paths are relative to the folder snakemake runs
# in (--directory), or absolute. Override any key on the command line: --config output=other-results
# The smsm program (a path, or a name found on PATH).
smsm: smsm

# The sample the model is built from, once: a segmentation (binary or label image) and, optionally, the
# intensity image on the same grid (target intensities and contour polarity come from it; "" for none).
sample:
  segmentation: sample/segmentation.nii.gz
  image: sample/image.nii.gz

# The images to segment: a pattern with {name}; every file that matches is one image of the cohort.
images: images/{name}.nii.gz

# Reference segmentations, where there are any: the same {name}. Images without a reference file are
# segmented but not evaluated (their Dice and Hausdorff95 are left empty in the table). "" for none.
references: references/{name}.nii.gz

# Everything the workflow writes goes here: model.vtp, segmentations/, evaluation/, statistics.csv.
output: results

# Extra options of `smsm generate` (e.g. "--preset lv --sensor-spacing 6") and of `smsm segment`
# (e.g. "--iterations 300", "--initial-transform placement.tfm"). Per-image options: segment_options_per_image.
generate_options: ""
segment_options: ""
# name: "options" pairs appended for single images, e.g. {patient07: "--landmarks patient07.csv"}.
segment_options_per_image: {}

# Threads each smsm process may use (Snakemake never runs more than --cores threads at once).
threads: 1

# One HTML report per image (OUTPUT/reports/NAME.html), linked from OUTPUT/index.html.
reports: true

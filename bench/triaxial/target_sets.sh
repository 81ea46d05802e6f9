# Sourced by density.sh and full_run.sh: the `grains run --set` overrides that replace a
# triaxial scene's consolidation (stages[1]) by the servo at 100 kPa with target_void_ratio
# (docs/triaxial.md "A chosen density"). The text is part of a checkpoint's scene hash: a
# change here stops the kept full runs from resuming.
#   target_sets VOID_RATIO FRICTION   -> the array target_sets_args
target_sets() {
  target_sets_args=(--set "stages[1].effects=[{type=\"triaxial\",mode=\"isotropic\",confining=1e5},{type=\"target_void_ratio\",void_ratio=$1,friction=$2}]"
    --set "stages[1].stop={steps=2000000,converged=true,min_steps=2000,check_every=500}")
}

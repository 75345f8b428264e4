"""The walk: state machine (Fig. 4.13), gait, planners per base model, engine, log, verdict."""

# The strategy's application for a SPIKE Prime hub under SPIKE-RT: what SPIKE-RT's application
# makefile (common/app.mk, or sdk/common/app.mk in the ET Robocon edition) adds from the
# application folder: the portable runtime (../runtime), the plan's tables (../strategy) and
# aek_spike.c, the binding. See README.md for the build.

# this folder and the export's, wherever the build runs
AEK_SPIKE_DIR := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
AEK_EXPORT_DIR := $(abspath $(AEK_SPIKE_DIR)/..)

# configure.rb names the application's object after its -A name (app.o for the ET Robocon
# edition's `make img=...`); this application's C is aek_spike.c. Each runtime source is found
# through vpath in APPL_DIRS and built by its name.
APPL_COBJS := $(filter-out $(APPLNAME).o aek_spike.o,$(APPL_COBJS)) aek_spike.o \
	aek_balancer.o \
	aek_conditions.o \
	aek_controllers.o \
	aek_correction.o \
	aek_geometry.o \
	aek_light.o \
	aek_odometry.o \
	aek_partition.o \
	aek_runtime.o \
	aek_state.o \
	aek_strategy.o

APPL_DIRS += $(AEK_EXPORT_DIR)/runtime $(AEK_EXPORT_DIR)/strategy

# real is float (AEK_REAL_DOUBLE is not defined); the sizes are the plan's (aek_config.h)
APPL_CFLAGS += -DAEK_USE_CONFIG

# the runtime needs <math.h>
LIBS += -lm

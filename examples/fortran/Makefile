# The Fortran examples, built with the `surfzone` module (client-sdk/fortran/surfzone.f90)
# against libsurfzone (cargo build --release -p surfzone-c).
#   make            builds airy_peer and errors
ROOT    ?= ../..
LIBDIR  ?= $(ROOT)/target/release
ifeq ($(origin FC),default)
FC      = gfortran
endif
FFLAGS  ?= -O2 -Wall -std=f2008
LDLIBS  += -L$(LIBDIR) -lsurfzone -Wl,-rpath,$(abspath $(LIBDIR))

all: airy_peer errors minimal_peer

surfzone.o surfzone.mod: $(ROOT)/client-sdk/fortran/surfzone.f90
	$(FC) $(FFLAGS) -c $< -o surfzone.o

airy_peer: airy_peer.f90 surfzone.o
	$(FC) $(FFLAGS) -o $@ $< surfzone.o $(LDLIBS)

errors: errors.f90 surfzone.o
	$(FC) $(FFLAGS) -o $@ $< surfzone.o $(LDLIBS)

minimal_peer: minimal_peer.f90 surfzone.o
	$(FC) $(FFLAGS) -o $@ $< surfzone.o $(LDLIBS)

clean:
	rm -f airy_peer errors minimal_peer surfzone.o surfzone.mod

.PHONY: all clean

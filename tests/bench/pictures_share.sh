#!/bin/bash
# tests/bench/pictures_share.sh BIN DATA PORT CAMPAIGN (DATA is deleted first): elapsed seconds until every job is COMPLETE and until no
# pictures are pending, with that daemon (2 jobs, one thread each).
BIN=$1; DATA=$2; PORT=$3; C=$4
rm -rf $DATA; mkdir -p $DATA
$BIN serve --data $DATA --port $PORT --jobs 2 --threads-per-job 1 > $DATA.log 2>&1 &
S=$!
sleep 2
t0=$(date +%s.%N)
$BIN submit $C --wait --server http://127.0.0.1:$PORT > /dev/null
t1=$(date +%s.%N)
while curl -s http://127.0.0.1:$PORT/metrics | grep -q "^pdsfem_pictures_pending [1-9]"; do sleep 0.2; done
t2=$(date +%s.%N)
kill -TERM $S; wait $S
python3 -c "print('results %.1f s, pictures done %.1f s' % ($t1-$t0, $t2-$t0))"

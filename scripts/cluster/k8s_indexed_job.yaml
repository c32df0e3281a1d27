# One sweep as a Kubernetes Indexed Job: pod with JOB_COMPLETION_INDEX = i (0-based) runs shard
# i+1 of 8 into a shared volume. Build an image with target/release/sweep and sweeps/ in /app.
#   kubectl apply -f scripts/cluster/k8s_indexed_job.yaml
# Retried pods resume: runs already stored are skipped.
apiVersion: batch/v1
kind: Job
metadata:
  name: wiper-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: sweep
          image: wiper-jump:latest
          workingDir: /app
          command: ["/bin/sh", "-c"]
          args:
            - exec /app/sweep run sweeps/default.json --out /data/default --shard $((JOB_COMPLETION_INDEX + 1))/8 --jobs 2 --resume --quiet
          resources:
            requests: { cpu: "2", memory: "256Mi" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: wiper-results }
